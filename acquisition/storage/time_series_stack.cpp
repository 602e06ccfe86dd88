#include "pinhole/acquisition/storage/time_series_stack.hpp"

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <optional>
#include <pugixml.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "pinhole/acquisition/storage/crash_point.hpp"
#include "pinhole/acquisition/storage/durable_file.hpp"
#include "tiff_handle.hpp"

namespace pinhole::acquisition {
namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kXmlBytesPerPlane = 600;

// One point's stack: its OME-XML and the IFD of every (z, c).
struct PointStack {
  pugi::xml_document doc;
  pugi::xml_node pixels;
  int size_z = 0, size_c = 0;
  std::uint32_t width = 0, height = 0;
  std::string type;
  std::map<std::pair<int, int>, int> ifd;               // (z, c) -> IFD
  std::map<std::pair<int, int>, pugi::xml_node> plane;  // (z, c) -> Plane
};

PointStack read_point(const fs::path& path) {
  detail::TiffHandle tif(path, "r");
  char* description = nullptr;
  tif.check(TIFFGetField(tif.get(), TIFFTAG_IMAGEDESCRIPTION, &description) == 1 && description,
            "has no OME-XML description");
  PointStack s;
  if (!s.doc.load_string(description))
    throw std::invalid_argument(path.string() + ": its OME-XML does not parse");
  const pugi::xml_node image = s.doc.child("OME").child("Image");
  s.pixels = image.child("Pixels");
  if (!s.pixels || image.next_sibling("Image")) {
    throw std::invalid_argument(path.string() + ": not a complete stack (one OME image)");
  }
  s.size_z = s.pixels.attribute("SizeZ").as_int();
  s.size_c = s.pixels.attribute("SizeC").as_int();
  s.width = s.pixels.attribute("SizeX").as_uint();
  s.height = s.pixels.attribute("SizeY").as_uint();
  s.type = s.pixels.attribute("Type").value();
  for (pugi::xml_node td : s.pixels.children("TiffData")) {
    s.ifd[{td.attribute("FirstZ").as_int(), td.attribute("FirstC").as_int()}] =
        td.attribute("IFD").as_int();
  }
  for (pugi::xml_node p : s.pixels.children("Plane")) {
    s.plane[{p.attribute("TheZ").as_int(), p.attribute("TheC").as_int()}] = p;
  }
  if (static_cast<int>(s.ifd.size()) != s.size_z * s.size_c) {
    throw std::invalid_argument(fmt::format("{}: {} of its {} planes are in the stack",
                                            path.string(), s.ifd.size(), s.size_z * s.size_c));
  }
  return s;
}

template <typename T>
void copy_tag(TIFF* src, TIFF* dst, ttag_t tag) {
  T value{};
  if (TIFFGetField(src, tag, &value) == 1) TIFFSetField(dst, tag, value);
}

void copy_plane_tags(TIFF* src, TIFF* dst) {
  for (ttag_t tag : {TIFFTAG_IMAGEWIDTH, TIFFTAG_IMAGELENGTH, TIFFTAG_ROWSPERSTRIP})
    copy_tag<std::uint32_t>(src, dst, tag);
  for (ttag_t tag :
       {TIFFTAG_BITSPERSAMPLE, TIFFTAG_SAMPLESPERPIXEL, TIFFTAG_SAMPLEFORMAT, TIFFTAG_PHOTOMETRIC,
        TIFFTAG_PLANARCONFIG, TIFFTAG_RESOLUTIONUNIT, TIFFTAG_COMPRESSION}) {
    copy_tag<std::uint16_t>(src, dst, tag);
  }
  for (ttag_t tag : {TIFFTAG_XRESOLUTION, TIFFTAG_YRESOLUTION}) copy_tag<float>(src, dst, tag);
  char* software = nullptr;
  if (TIFFGetField(src, TIFFTAG_SOFTWARE, &software) == 1 && software)
    TIFFSetField(dst, TIFFTAG_SOFTWARE, software);
}

// Whether the directory at `offset` and every value it points to lie inside
// the file's `size` bytes (libtiff forgives a value cut short at the end).
bool directory_inside(const fs::path& path, std::uint64_t offset, bool bigtiff,
                      std::uint64_t size) {
  std::ifstream in(path, std::ios::binary);
  const auto read = [&](std::uint64_t at, int bytes) -> std::optional<std::uint64_t> {
    if (at + static_cast<std::uint64_t>(bytes) > size) return std::nullopt;
    unsigned char b[8] = {};
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(reinterpret_cast<char*>(b), bytes)) return std::nullopt;
    std::uint64_t v = 0;
    for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | b[i];  // little-endian, as written
    return v;
  };
  const int count_bytes = bigtiff ? 8 : 2, entry_bytes = bigtiff ? 20 : 12;
  const int value_bytes = bigtiff ? 8 : 4;
  const auto entries = read(offset, count_bytes);
  if (!entries) return false;
  const std::uint64_t first = offset + static_cast<std::uint64_t>(count_bytes);
  if (!read(first + *entries * entry_bytes, value_bytes)) return false;  // the next-IFD link
  for (std::uint64_t e = 0; e < *entries; ++e) {
    const std::uint64_t at = first + e * static_cast<std::uint64_t>(entry_bytes);
    const auto type = read(at + 2, 2);
    const auto n = read(at + 4, bigtiff ? 8 : 4);
    const auto where = read(at + (bigtiff ? 12 : 8), value_bytes);
    if (!type || !n || !where) return false;
    static constexpr int kTypeBytes[] = {0, 1, 1, 2, 4, 8, 1, 1, 2, 4, 8, 4, 8, 4, 0, 0, 8, 8, 8};
    const std::uint64_t bytes = *type < 19 ? *n * static_cast<std::uint64_t>(kTypeBytes[*type]) : 0;
    if (bytes > static_cast<std::uint64_t>(value_bytes) && *where + bytes > size) return false;
  }
  return true;
}

}  // namespace

JoinedStack join_time_points(const std::vector<fs::path>& stacks,
                             const std::vector<double>& start_s, const fs::path& out,
                             std::uint64_t classic_limit_bytes) {
  if (stacks.empty()) throw std::invalid_argument("join_time_points: no stacks");
  if (start_s.size() != stacks.size())
    throw std::invalid_argument("join_time_points: one start time per stack");
  std::vector<PointStack> points;
  std::uint64_t bytes = 0;
  for (const fs::path& p : stacks) {
    points.push_back(read_point(p));
    bytes += fs::file_size(p);
    const PointStack& a = points.front();
    const PointStack& b = points.back();
    if (a.size_z != b.size_z || a.size_c != b.size_c || a.width != b.width ||
        a.height != b.height || a.type != b.type) {
      throw std::invalid_argument(
          fmt::format("{}: {}x{}x{} planes of {} in {} channels, the first point has {}x{}x{} "
                      "of {} in {}",
                      p.string(), b.width, b.height, b.size_z, b.type, b.size_c, a.width, a.height,
                      a.size_z, a.type, a.size_c));
    }
  }
  JoinedStack joined{static_cast<int>(stacks.size()), points.front().size_z, points.front().size_c,
                     false};
  const std::uint64_t planes = std::uint64_t(joined.points) * joined.size_z * joined.size_c;
  joined.bigtiff = bytes + planes * kXmlBytesPerPlane > classic_limit_bytes;

  // The first point's XML with every point's planes.
  pugi::xml_document& doc = points.front().doc;
  pugi::xml_node pixels = points.front().pixels;
  pixels.attribute("SizeT").set_value(joined.points);
  pixels.attribute("DimensionOrder").set_value("XYCZT");
  std::vector<pugi::xml_node> old;
  for (pugi::xml_node n : pixels.children()) {
    const std::string name = n.name();
    if (name == "TiffData" || name == "Plane") old.push_back(n);
  }
  int ifd = 0;
  for (int t = 0; t < joined.points; ++t) {
    for (int z = 0; z < joined.size_z; ++z) {
      for (int c = 0; c < joined.size_c; ++c, ++ifd) {
        auto td = pixels.append_child("TiffData");
        td.append_attribute("IFD") = ifd;
        td.append_attribute("FirstZ") = z;
        td.append_attribute("FirstC") = c;
        td.append_attribute("FirstT") = t;
        td.append_attribute("PlaneCount") = 1;
      }
    }
  }
  for (int t = 0; t < joined.points; ++t) {
    for (int z = 0; z < joined.size_z; ++z) {
      for (int c = 0; c < joined.size_c; ++c) {
        auto found = points[t].plane.find({z, c});
        pugi::xml_node plane = found != points[t].plane.end() ? pixels.append_copy(found->second)
                                                              : pixels.append_child("Plane");
        if (found == points[t].plane.end()) {
          plane.append_attribute("TheZ") = z;
          plane.append_attribute("TheC") = c;
        }
        if (!plane.attribute("TheT")) plane.append_attribute("TheT");
        plane.attribute("TheT").set_value(t);
        const double own = plane.attribute("DeltaT").as_double(0.0);
        if (!plane.attribute("DeltaT")) plane.append_attribute("DeltaT");
        plane.attribute("DeltaT").set_value(start_s[t] + own);
        if (!plane.attribute("DeltaTUnit")) plane.append_attribute("DeltaTUnit") = "s";
      }
    }
  }
  // The new TiffData all precede the new Planes, as the schema orders them.
  for (pugi::xml_node n : old) pixels.remove_child(n);
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  doc.save(xml, "  ", pugi::format_default | pugi::format_no_declaration);

  const fs::path partial = fs::path(out.string() + ".partial");
  {
    detail::TiffHandle dst(partial, joined.bigtiff ? "w8m" : "wm");
    std::vector<std::uint8_t> strip;
    for (int t = 0; t < joined.points; ++t) {
      detail::TiffHandle src(stacks[t], "rmc");
      for (int z = 0; z < joined.size_z; ++z) {
        for (int c = 0; c < joined.size_c; ++c) {
          const int k = points[t].ifd.at({z, c});
          src.check(TIFFSetDirectory(src.get(), static_cast<tdir_t>(k)) == 1,
                    fmt::format("cannot read IFD {}", k));
          copy_plane_tags(src.get(), dst.get());
          if (t == 0 && z == 0 && c == 0) {
            dst.check(TIFFSetField(dst.get(), TIFFTAG_IMAGEDESCRIPTION, xml.str().c_str()) == 1,
                      "cannot set the OME-XML");
          }
          const std::uint32_t strips = TIFFNumberOfStrips(src.get());
          for (std::uint32_t i = 0; i < strips; ++i) {
            const std::uint64_t n = TIFFGetStrileByteCount(src.get(), i);
            strip.resize(static_cast<std::size_t>(n));
            const auto size = static_cast<tmsize_t>(n);
            src.check(TIFFReadRawStrip(src.get(), i, strip.data(), size) == size,
                      fmt::format("cannot read strip {}", i));
            dst.check(TIFFWriteRawStrip(dst.get(), i, strip.data(), size) == size,
                      fmt::format("cannot write strip {}", i));
          }
          dst.check(TIFFWriteDirectory(dst.get()) == 1, "cannot write a directory");
        }
      }
    }
    dst.close();
  }
  sync_path(partial);
  crash_point("series-join-written");
  fs::rename(partial, out);
  sync_path(out.parent_path().empty() ? fs::path(".") : out.parent_path());
  crash_point("series-joined");
  return joined;
}

std::optional<JoinedStack> complete_joined_stack(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  const std::uint64_t file_bytes = fs::file_size(path, ec);
  if (ec) return std::nullopt;
  try {
    detail::TiffHandle tif(path, "r");
    char* description = nullptr;
    if (TIFFGetField(tif.get(), TIFFTAG_IMAGEDESCRIPTION, &description) != 1 || !description)
      return std::nullopt;
    pugi::xml_document doc;
    if (!doc.load_string(description)) return std::nullopt;
    const pugi::xml_node pixels = doc.child("OME").child("Image").child("Pixels");
    JoinedStack joined{pixels.attribute("SizeT").as_int(), pixels.attribute("SizeZ").as_int(),
                       pixels.attribute("SizeC").as_int(), TIFFIsBigTIFF(tif.get()) != 0};
    if (joined.points < 1 || joined.size_z < 1 || joined.size_c < 1) return std::nullopt;
    const std::int64_t planes = std::int64_t(joined.points) * joined.size_z * joined.size_c;
    std::int64_t seen = 0;
    std::uint32_t strips = 0;
    std::uint64_t last_offset = 0;
    do {
      ++seen;
      last_offset = TIFFCurrentDirOffset(tif.get());
      strips = TIFFNumberOfStrips(tif.get());
      if (strips == 0) return std::nullopt;
      for (std::uint32_t i = 0; i < strips; ++i) {
        const std::uint64_t offset = TIFFGetStrileOffset(tif.get(), i);
        const std::uint64_t bytes = TIFFGetStrileByteCount(tif.get(), i);
        if (bytes == 0 || offset + bytes > file_bytes) return std::nullopt;
      }
    } while (seen < planes + 1 && TIFFReadDirectory(tif.get()) == 1);
    if (seen != planes) return std::nullopt;
    if (!directory_inside(path, last_offset, joined.bigtiff, file_bytes)) return std::nullopt;
    // The last plane's pixels come back: the file holds them, not only their directory.
    std::vector<std::uint8_t> strip;
    for (std::uint32_t i = 0; i < strips; ++i) {
      const std::uint64_t n = TIFFGetStrileByteCount(tif.get(), i);
      strip.resize(static_cast<std::size_t>(n));
      const auto size = static_cast<tmsize_t>(n);
      if (TIFFReadRawStrip(tif.get(), i, strip.data(), size) != size) return std::nullopt;
    }
    if (!tif.last_error().empty()) return std::nullopt;  // a tag libtiff could not read
    return joined;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void remove_point_stacks(const std::vector<fs::path>& stacks) {
  for (std::size_t i = 0; i < stacks.size(); ++i) {
    std::error_code ignored;  // one already gone (an earlier removal that died) is no matter
    fs::remove(stacks[i], ignored);
    if (i == 0) crash_point("point-stack-removed");
  }
  if (!stacks.empty()) {
    const fs::path dir = stacks.front().parent_path();
    sync_path(dir.empty() ? fs::path(".") : dir);
  }
}

}  // namespace pinhole::acquisition
