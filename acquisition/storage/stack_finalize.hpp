#pragma once
// Turns the planes of an acquisition-order NAME.partial file into the final
// z-ordered OME-TIFF NAME: shared by OmeTiffWriter::close() and by recovery
// after a crash, so a recovered stack is laid out exactly like a finished one.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"

namespace pinhole::acquisition::detail {

struct PartialPlane {
  PlaneIndex index;
  drivers::FrameMeta meta;
  std::uint64_t ifd_offset = 0;  // where its IFD is in the partial file
};

struct FinalizeNote {
  bool interrupted = false;     // recovered after the writing process died
  std::string recovered_from;   // the partial file's name
};

// Writes `final_path` from the planes (in partial-file order) and removes the
// partial file. The copy goes to NAME.zorder.partial first, is fsynced, then
// renamed, so a crash at any point leaves the partial file or the final one.
ClosedStack finalize_stack(const std::filesystem::path& partial, const std::filesystem::path& final_path,
                           const StackLayout& layout, const OmeTiffWriterOptions& options, bool bigtiff,
                           const std::vector<PartialPlane>& planes, const FinalizeNote& note);

}  // namespace pinhole::acquisition::detail
