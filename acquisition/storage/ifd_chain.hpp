#pragma once
// The linked list of IFDs at the byte level: libtiff can append directories
// but not reorder them, and the writer appends planes in acquisition order yet
// wants them in z order at close. Relinking only rewrites the next-IFD
// pointers; pixel data and directories stay where they are.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace pinhole::acquisition::detail {

// Offsets of the IFDs in chain order. Throws TiffError on a malformed chain.
std::vector<std::uint64_t> read_ifd_chain(const std::filesystem::path& path);

// Makes `offsets` (each an existing IFD of the file) the whole chain, in that
// order. IFDs left out stay in the file but are no longer reachable.
// An offset given twice is refused (it would make a loop).
void relink_ifd_chain(const std::filesystem::path& path, const std::vector<std::uint64_t>& offsets);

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
