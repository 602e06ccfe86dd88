#pragma once
// The linked list of IFDs at the byte level: libtiff can append directories
// but not reorder them, and the writer appends planes in acquisition order yet
// wants them in z order at close. Relinking only rewrites the next-IFD
// pointers; pixel data and directories stay where they are.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace pinhole::acquisition::detail {

// Offsets of the IFDs in chain order. Throws TiffError on a malformed chain.
std::vector<std::uint64_t> read_ifd_chain(const std::filesystem::path& path);

// Makes `offsets` (each an existing IFD of the file) the whole chain, in that
// order. IFDs left out stay in the file but are no longer reachable.
void relink_ifd_chain(const std::filesystem::path& path, const std::vector<std::uint64_t>& offsets);

}  // namespace pinhole::acquisition::detail
