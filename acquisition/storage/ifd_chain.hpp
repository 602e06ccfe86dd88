#pragma once
// The linked list of IFDs at the byte level, for what libtiff does not say:
// where each IFD is, and whether tag data lie past the end of the file.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace pinhole::acquisition::detail {

// Offsets of the IFDs in chain order, at most `max_count` of them (what lies
// beyond is not looked at). Throws TiffError on a malformed chain.
std::vector<std::uint64_t> read_ifd_chain(const std::filesystem::path& path,
                                          std::size_t max_count = static_cast<std::size_t>(-1));

// Checks that the IFD at `ifd_offset` and every tag value it stores outside
// itself lie inside the file. libtiff drops such a tag with only a warning,
// which would make a truncated OME-TIFF look like a plain one. Returns what is
// wrong, or "" if nothing is.
class IfdBoundsChecker {
 public:
  explicit IfdBoundsChecker(const std::filesystem::path& path);
  ~IfdBoundsChecker();
  std::string problem(std::uint64_t ifd_offset);
  // The offset of the IFD after this one (0 at the end of the chain).
  std::uint64_t next_offset(std::uint64_t ifd_offset);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pinhole::acquisition::detail
