#pragma once
// Finishing a stack whose writer died (kill -9, crash, power loss): the planes
// of NAME.ome.tif.partial that were completely written become NAME.ome.tif,
// laid out like any stack close() finishes, its OME-XML marked interrupted and
// saying which planes exist. A plane counts only if its IFD, its strips and its
// journal entry lie inside the file and its pixels match the journal's CRC-32;
// the walk stops at the first plane that does not, since later ones were
// written after it.

#include <filesystem>
#include <string>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"

namespace pinhole::acquisition {

struct RecoveredStack {
  std::filesystem::path partial;   // what was recovered from (removed afterwards)
  ClosedStack stack;               // the finished file and which planes it holds
  int planes_recovered = 0;
  std::string stopped_because;     // why the walk ended before the end of the chain, "" if it did not
  bool was_finished = false;       // NAME existed already (crash after the final rename): partial dropped
};

// No plane of `partial` was completely written: the scan died before its first
// plane reached the disk, or the file is no partial stack at all (the file
// alone cannot tell the two apart; the scan's report can).
class NoCompletePlane : public TiffError {
 public:
  NoCompletePlane(const std::filesystem::path& path, const std::string& problem, bool header_only)
      : TiffError(path, problem), header_only_(header_only) {}
  // Nothing past a TIFF header (or not even that): nothing is lost by removing it.
  bool header_only() const noexcept { return header_only_; }

 private:
  bool header_only_;
};

// NoCompletePlane as above; TiffError when `partial` cannot be read at all.
// The file is left untouched then.
RecoveredStack recover_partial_stack(const std::filesystem::path& partial);

// NAME for NAME.partial; std::invalid_argument for any other name.
std::filesystem::path final_stack_path(const std::filesystem::path& partial);

}  // namespace pinhole::acquisition
