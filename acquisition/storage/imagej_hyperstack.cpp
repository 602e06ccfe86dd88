#include "pinhole/acquisition/storage/imagej_hyperstack.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <fstream>
#include <vector>

#include "pinhole/acquisition/storage/tiff_error.hpp"

namespace pinhole::acquisition {

namespace {

// ImageJ reads the pixels of a stack its description announces from the first
// plane's offset on, contiguously, and ignores the other IFDs (its own writer's
// layout). So the planes go back to back after the header, and every IFD (which
// other readers use) follows them, each pointing into that run.
constexpr std::uint32_t kHeaderBytes = 8;

// ImageJ's description; "\u00B5m" is how ImageJ itself writes the unit (ASCII), and reads it back
// as µm.
std::string description_of(const ImageJStack& s) {
  std::string d =
      fmt::format("ImageJ=1.11a\nimages={}\nchannels={}\nslices={}\nframes=1\nhyperstack=true\n",
                  s.channels * s.slices, s.channels, s.slices);
  if (s.channels > 1) d += "mode=composite\n";
  d += fmt::format("unit=\\u00B5m\nspacing={:.17g}\nloop=false\n", s.voxel_um[2]);
  return d;
}

// Little-endian bytes, whatever the host's order.
struct Bytes {
  std::vector<std::uint8_t> data;
  void u16(std::uint16_t v) {
    data.push_back(static_cast<std::uint8_t>(v));
    data.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) data.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
};

enum : std::uint16_t { kShort = 3, kLong = 4, kAscii = 2, kRational = 5 };

struct Entry {
  std::uint16_t tag, type;
  std::uint32_t count, value;  // the value itself, or where it is (ASCII, RATIONAL)
};

// One IFD at `at`, its out-of-line values (strings, rationals) right after its entries.
Bytes ifd_bytes(std::uint32_t at, const ImageJStack& s, std::uint32_t strip_offset,
                std::uint32_t strip_bytes, bool first, std::uint32_t next,
                const std::string& description) {
  const std::uint32_t pixel_um_e6_x = static_cast<std::uint32_t>(std::lround(s.voxel_um[0] * 1e6));
  const std::uint32_t pixel_um_e6_y = static_cast<std::uint32_t>(std::lround(s.voxel_um[1] * 1e6));
  const std::string software = s.software;
  const int n_entries = first ? 17 : 15;
  std::uint32_t extra = at + 2 + 12 * static_cast<std::uint32_t>(n_entries) + 4;
  const auto place = [&](std::uint32_t bytes) {
    const std::uint32_t where = extra;
    extra += bytes + (bytes & 1);  // word aligned
    return where;
  };
  const std::uint32_t x_res = place(8), y_res = place(8);
  const std::uint32_t desc = first ? place(static_cast<std::uint32_t>(description.size() + 1)) : 0;
  const std::uint32_t soft = first ? place(static_cast<std::uint32_t>(software.size() + 1)) : 0;
  const bool wide = s.format == drivers::PixelFormat::Mono16;
  std::vector<Entry> entries = {{254, kLong, 1, 0},        {256, kLong, 1, s.width},
                                {257, kLong, 1, s.height}, {258, kShort, 1, wide ? 16u : 8u},
                                {259, kShort, 1, 1},   // no compression
                                {262, kShort, 1, 1}};  // min is black
  if (first)
    entries.push_back({270, kAscii, static_cast<std::uint32_t>(description.size() + 1), desc});
  entries.insert(entries.end(), {{273, kLong, 1, strip_offset},
                                 {277, kShort, 1, 1},
                                 {278, kLong, 1, s.height},
                                 {279, kLong, 1, strip_bytes},
                                 {282, kRational, 1, x_res},
                                 {283, kRational, 1, y_res},
                                 {284, kShort, 1, 1},    // contiguous
                                 {296, kShort, 1, 1}});  // no unit: ImageJ's description says µm
  if (first)
    entries.push_back({305, kAscii, static_cast<std::uint32_t>(software.size() + 1), soft});
  entries.push_back({339, kShort, 1, 1});  // unsigned integers
  Bytes b;
  b.u16(static_cast<std::uint16_t>(entries.size()));
  for (const Entry& e : entries) {
    b.u16(e.tag);
    b.u16(e.type);
    b.u32(e.count);
    if (e.type == kShort) {
      b.u16(static_cast<std::uint16_t>(e.value));
      b.u16(0);
    } else {
      b.u32(e.value);
    }
  }
  b.u32(next);
  // Pixels per µm as 10^6 / (µm per pixel x 10^6): ImageJ's 1 / XResolution is the pixel size to
  // the digit.
  for (std::uint32_t denominator : {pixel_um_e6_x, pixel_um_e6_y}) {
    b.u32(1000000);
    b.u32(denominator);
  }
  for (const std::string* text : first ? std::vector<const std::string*>{&description, &software}
                                       : std::vector<const std::string*>{}) {
    b.data.insert(b.data.end(), text->begin(), text->end());
    b.data.push_back(0);
    if ((text->size() + 1) & 1) b.data.push_back(0);
  }
  return b;
}

}  // namespace

void write_imagej_hyperstack(const std::filesystem::path& out, const ImageJStack& s,
                             const std::function<drivers::Frame(int c, int z)>& plane) {
  const bool wide = s.format == drivers::PixelFormat::Mono16;
  const std::uint64_t plane_bytes = std::uint64_t{s.width} * s.height * (wide ? 2 : 1);
  const int planes = s.channels * s.slices;
  const std::uint64_t data_bytes = plane_bytes * static_cast<std::uint64_t>(planes);
  // Room for the IFDs after the data, generously: a classic TIFF's offsets are 32 bits.
  const std::uint64_t ifd_room =
      static_cast<std::uint64_t>(planes) * 256 + 4096 + s.software.size();
  if (kHeaderBytes + data_bytes + ifd_room >= kImageJTiffLimitBytes) {
    throw TiffError(
        out, fmt::format("{:.1f} GiB of pixels: ImageJ's own reader opens classic TIFF only (under "
                         "4 GiB); open the OME-TIFF with Bio-Formats (Fiji) instead",
                         data_bytes / double(std::uint64_t(1) << 30)));
  }
  if (!(s.voxel_um[0] > 0 && s.voxel_um[1] > 0 && s.voxel_um[2] > 0)) {
    throw TiffError(out, "the voxel size must be positive on every axis");
  }
  std::ofstream file(out, std::ios::binary | std::ios::trunc);
  if (!file) throw TiffError(out, "cannot create the file");
  const auto write = [&](const std::uint8_t* p, std::size_t n, const std::string& what) {
    file.write(reinterpret_cast<const char*>(p), static_cast<std::streamsize>(n));
    if (!file) throw TiffError(out, "cannot write " + what);
  };
  Bytes header;
  header.data = {'I', 'I', 42, 0};
  const std::uint32_t first_ifd =
      static_cast<std::uint32_t>(kHeaderBytes + data_bytes + (data_bytes & 1));
  header.u32(first_ifd);
  write(header.data.data(), header.data.size(), "the header");
  for (int z = 0; z < s.slices; ++z) {
    for (int c = 0; c < s.channels; ++c) {
      drivers::Frame f = plane(c, z);
      const std::string where = fmt::format("plane c={} z={}", c, z);
      if (f.width != s.width || f.height != s.height || f.format != s.format ||
          f.pixels.size() != plane_bytes) {
        throw TiffError(out, where + " differs in size or format from the stack");
      }
      if (wide && std::endian::native == std::endian::big) {
        for (std::size_t i = 0; i + 1 < f.pixels.size(); i += 2)
          std::swap(f.pixels[i], f.pixels[i + 1]);
      }
      write(f.pixels.data(), f.pixels.size(), where);
    }
  }
  if (data_bytes & 1) write(header.data.data(), 1, "the padding");  // IFDs start on a word boundary
  const std::string description = description_of(s);
  std::uint32_t at = first_ifd;
  for (int k = 0; k < planes; ++k) {
    const std::uint32_t offset =
        static_cast<std::uint32_t>(kHeaderBytes + plane_bytes * static_cast<std::uint64_t>(k));
    // The size of this IFD, to know where the next one starts.
    const std::size_t size =
        ifd_bytes(at, s, offset, static_cast<std::uint32_t>(plane_bytes), k == 0, 0, description)
            .data.size();
    const std::uint32_t next = k + 1 < planes ? at + static_cast<std::uint32_t>(size) : 0;
    const Bytes ifd = ifd_bytes(at, s, offset, static_cast<std::uint32_t>(plane_bytes), k == 0,
                                next, description);
    write(ifd.data.data(), ifd.data.size(), fmt::format("the directory of plane {}", k));
    at = next;
  }
  file.close();
  if (!file) throw TiffError(out, "cannot close the file");
}

}  // namespace pinhole::acquisition
