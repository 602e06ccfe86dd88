#include "pinhole/acquisition/storage/stack_recovery.hpp"

#include <tiffio.h>

#include <fmt/format.h>

#include <set>
#include <stdexcept>

#include "ifd_chain.hpp"
#include "partial_journal.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "stack_finalize.hpp"
#include "tiff_handle.hpp"

namespace pinhole::acquisition {

namespace fs = std::filesystem;

fs::path final_stack_path(const fs::path& partial) {
  const std::string name = partial.string();
  const std::string suffix = ".partial";
  if (name.size() <= suffix.size() || !name.ends_with(suffix) || name.ends_with(".zorder.partial"))
    throw std::invalid_argument(fmt::format("{}: not a partial stack (the name does not end in .partial)", name));
  return name.substr(0, name.size() - suffix.size());
}

namespace {

struct Walk {
  std::vector<detail::PartialPlane> planes;
  StackLayout layout;
  TiffCompression compression = TiffCompression::None;
  bool bigtiff = false;
  std::string stopped_because;
};

// Why the plane at `ifd` cannot be trusted, or "" (then `entry` is filled in).
std::string check_plane(detail::TiffHandle& tif, std::uint64_t ifd, std::uint64_t file_size, const StackLayout* layout,
                        std::optional<detail::JournalEntry>& entry) {
  TIFF* t = tif.get();
  if (TIFFSetSubDirectory(t, ifd) != 1) return fmt::format("the IFD at byte {} does not parse", ifd);
  char* text = nullptr;
  if (TIFFGetField(t, TIFFTAG_IMAGEDESCRIPTION, &text) != 1 || !text)
    return fmt::format("the plane at byte {} has no journal entry", ifd);
  entry = detail::parse_journal(text);
  if (!entry) return fmt::format("the plane at byte {} has no valid journal entry", ifd);
  const StackLayout& L = layout ? *layout : *entry->layout;
  if (!layout && !entry->layout) return "the first plane does not carry the stack layout";
  std::uint32_t width = 0, height = 0;
  TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(t, TIFFTAG_IMAGELENGTH, &height);
  if (width != L.width || height != L.height) return fmt::format("the plane at byte {} is not {}x{}", ifd, L.width, L.height);
  const PlaneIndex p = entry->index;
  if (p.z < 0 || p.z >= L.size_z || p.c < 0 || p.c >= L.size_c)
    return fmt::format("the plane at byte {} claims grid position z={} c={} outside the stack", ifd, p.z, p.c);
  const std::uint32_t strips = TIFFNumberOfStrips(t);
  for (std::uint32_t i = 0; i < strips; ++i) {
    const std::uint64_t at = TIFFGetStrileOffset(t, i), n = TIFFGetStrileByteCount(t, i);
    if (n == 0 || at > file_size || n > file_size - at)
      return fmt::format("strip {} of the plane at byte {} lies past the end of the file", i, ifd);
  }
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(L.bytes_per_plane()));
  std::size_t filled = 0;
  for (std::uint32_t i = 0; i < strips && filled < pixels.size(); ++i) {
    const tmsize_t n = TIFFReadEncodedStrip(t, i, pixels.data() + filled, static_cast<tmsize_t>(pixels.size() - filled));
    if (n <= 0) return fmt::format("strip {} of the plane at byte {} does not decode", i, ifd);
    filled += static_cast<std::size_t>(n);
  }
  if (filled != pixels.size()) return fmt::format("the plane at byte {} holds {} of {} bytes", ifd, filled, pixels.size());
  if (detail::pixel_crc32(pixels.data(), pixels.size()) != entry->crc32)
    return fmt::format("the pixels of plane z={} c={} do not match their CRC-32 (not completely written)", p.z, p.c);
  return {};
}

Walk walk_partial(const fs::path& partial) {
  Walk walk;
  const std::uint64_t size = fs::file_size(partial);
  detail::IfdBoundsChecker bounds(partial);  // TiffError without a TIFF header
  detail::TiffHandle tif(partial, "rmc");     // "c": strips as written, so their extents can be checked
  walk.bigtiff = TIFFIsBigTIFF(tif.get());
  std::set<std::uint64_t> seen;
  std::set<PlaneIndex> taken;
  std::uint64_t ifd = detail::read_ifd_chain(partial, 1).at(0);
  while (ifd != 0) {
    if (!seen.insert(ifd).second) {
      walk.stopped_because = fmt::format("the IFD chain loops back to byte {}", ifd);
      break;
    }
    if (std::string why = bounds.problem(ifd); !why.empty()) {
      walk.stopped_because = why;
      break;
    }
    std::optional<detail::JournalEntry> entry;
    if (std::string why = check_plane(tif, ifd, size, walk.planes.empty() ? nullptr : &walk.layout, entry); !why.empty()) {
      if (walk.planes.empty()) throw NoCompletePlane(partial, "not a partial stack pinhole can recover: " + why, false);
      walk.stopped_because = why;
      break;
    }
    if (walk.planes.empty()) {
      walk.layout = *entry->layout;
      walk.compression = entry->compression;
    }
    if (!taken.insert(entry->index).second) {
      walk.stopped_because = fmt::format("plane z={} c={} appears twice", entry->index.z, entry->index.c);
      break;
    }
    walk.planes.push_back({entry->index, entry->meta, ifd});
    std::uint64_t next = 0;
    try {
      next = bounds.next_offset(ifd);
    } catch (const TiffError&) {
      break;  // the last IFD's link was being written: the chain ends here
    }
    ifd = next > size ? 0 : next;
  }
  if (walk.planes.empty()) throw NoCompletePlane(partial, "no plane was completely written: " + walk.stopped_because, false);
  return walk;
}

}  // namespace

RecoveredStack recover_partial_stack(const fs::path& partial) {
  RecoveredStack out;
  out.partial = partial;
  const fs::path final_path = final_stack_path(partial);
  if (!fs::exists(partial)) throw TiffError(partial, "no such file");
  // A classic TIFF header is 8 bytes, a BigTIFF one 16: the writer puts it down before the first plane.
  if (fs::file_size(partial) <= 16) {
    throw NoCompletePlane(partial, "empty: the scan died before its first plane", true);
  }
  const Walk walk = walk_partial(partial);
  if (fs::exists(final_path)) {
    // The crash came after the z-ordered copy was renamed into place: that file is whole.
    StackReader check(final_path);
    out.was_finished = true;
    out.stack.path = final_path;
    out.planes_recovered = static_cast<int>(walk.planes.size());
    std::error_code ec;
    fs::remove(partial, ec);
    return out;
  }
  fs::path stale = final_path;
  stale += ".zorder.partial";
  std::error_code ec;
  fs::remove(stale, ec);  // a copy the crash interrupted; the partial file is the original
  OmeTiffWriterOptions options;
  options.compression = walk.compression;
  out.stack = detail::finalize_stack(partial, final_path, walk.layout, options, walk.bigtiff, walk.planes,
                                     {true, partial.filename().string()});
  out.planes_recovered = static_cast<int>(walk.planes.size());
  out.stopped_because = walk.stopped_because;
  return out;
}

}  // namespace pinhole::acquisition
