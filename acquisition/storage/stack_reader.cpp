#include "pinhole/acquisition/storage/stack_reader.hpp"

#include <fmt/format.h>
#include <tiffio.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "ifd_chain.hpp"
#include "imagej_description.hpp"
#include "length_units.hpp"
#include "ome_xml.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "tiff_handle.hpp"
#include "tifffile_shaped.hpp"

namespace pinhole::acquisition {
namespace fs = std::filesystem;

std::string_view to_string(StackKind kind) {
  switch (kind) {
    case StackKind::Ome: return "OME-TIFF";
    case StackKind::ImageJ: return "ImageJ TIFF";
    case StackKind::Plain: return "plain TIFF";
  }
  return "?";
}

std::optional<double> StackInfo::plane_position_z_um(int c, int z) const {
  if (c < 0 || c >= size_c || z < 0 || z >= size_z) return std::nullopt;
  const auto i = static_cast<std::size_t>(c) * static_cast<std::size_t>(size_z) + static_cast<std::size_t>(z);
  return i < position_z_um.size() ? position_z_um[i] : std::nullopt;
}

namespace {

// A pathological file with millions of tiny IFDs is refused rather than walked.
constexpr std::size_t kMaxIfds = 1u << 20;

struct Ifd {
  std::uint64_t offset = 0;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint16_t bits = 0;
  std::uint16_t samples = 1;
  std::uint16_t sample_format = SAMPLEFORMAT_UINT;
  std::optional<std::uint16_t> photometric;
  std::uint16_t compression = COMPRESSION_NONE;
  bool tiled = false;
  std::uint32_t rows_per_strip = 0;
  std::uint32_t tile_width = 0;
  std::uint32_t tile_height = 0;
  std::string data_problem;  // first strip/tile that lies outside the file, if any
  float x_resolution = 0.0f;
  float y_resolution = 0.0f;
  std::uint16_t resolution_unit = RESUNIT_NONE;
};

Ifd read_ifd(TIFF* tif, std::uint64_t file_size) {
  Ifd d;
  d.offset = TIFFCurrentDirOffset(tif);
  TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &d.width);
  TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &d.height);
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &d.bits);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &d.samples);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &d.sample_format);
  std::uint16_t photometric = 0;
  if (TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric)) d.photometric = photometric;
  TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &d.compression);
  d.tiled = TIFFIsTiled(tif);
  if (d.tiled) {
    TIFFGetField(tif, TIFFTAG_TILEWIDTH, &d.tile_width);
    TIFFGetField(tif, TIFFTAG_TILELENGTH, &d.tile_height);
  } else {
    TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &d.rows_per_strip);
  }
  TIFFGetField(tif, TIFFTAG_XRESOLUTION, &d.x_resolution);
  TIFFGetField(tif, TIFFTAG_YRESOLUTION, &d.y_resolution);
  TIFFGetFieldDefaulted(tif, TIFFTAG_RESOLUTIONUNIT, &d.resolution_unit);

  const std::uint32_t n = d.tiled ? TIFFNumberOfTiles(tif) : TIFFNumberOfStrips(tif);
  for (std::uint32_t i = 0; i < n && d.data_problem.empty(); ++i) {
    int err = 0;
    const std::uint64_t at = TIFFGetStrileOffsetWithErr(tif, i, &err);
    const std::uint64_t bytes = err ? 0 : TIFFGetStrileByteCountWithErr(tif, i, &err);
    const char* what = d.tiled ? "tile" : "strip";
    if (err) d.data_problem = fmt::format("the offset or size of {} {} cannot be read", what, i);
    else if (bytes == 0) d.data_problem = fmt::format("{} {} has no data", what, i);
    else if (at > file_size || bytes > file_size - at)
      d.data_problem = fmt::format("{} {} ends at byte {}, past the end of the file ({} bytes): truncated?", what, i,
                                   at + bytes, file_size);
  }
  return d;
}

// The first bytes decide whether libtiff is worth asking at all, and give a
// plainer message for a file that is not a TIFF.
void check_signature(const fs::path& path, std::uint64_t size) {
  if (size < 8) throw TiffError(path, fmt::format("not a TIFF file (only {} bytes)", size));
  std::array<unsigned char, 4> b{};
  std::ifstream f(path, std::ios::binary);
  f.read(reinterpret_cast<char*>(b.data()), 4);
  if (!f) throw TiffError(path, "cannot read the file");
  const bool ii = b[0] == 'I' && b[1] == 'I' && (b[2] == 42 || b[2] == 43) && b[3] == 0;
  const bool mm = b[0] == 'M' && b[1] == 'M' && b[2] == 0 && (b[3] == 42 || b[3] == 43);
  if (!ii && !mm)
    throw TiffError(path, fmt::format("not a TIFF file (starts with bytes {:02x} {:02x} {:02x} {:02x})", b[0], b[1],
                                      b[2], b[3]));
}

// Pixel size in µm from the TIFF resolution tags, when their unit is physical.
std::optional<double> pixel_um_from_resolution(float pixels_per_unit, std::optional<double> um_per_unit) {
  if (!um_per_unit || !(pixels_per_unit > 0.0f) || !std::isfinite(pixels_per_unit)) return std::nullopt;
  return *um_per_unit / static_cast<double>(pixels_per_unit);
}

std::optional<double> um_per_resolution_unit(std::uint16_t unit) {
  if (unit == RESUNIT_CENTIMETER) return 1e4;
  if (unit == RESUNIT_INCH) return 25400.0;
  return std::nullopt;
}

}  // namespace

struct StackReader::State {
  StackInfo info;
  std::unique_ptr<detail::TiffHandle> tiff;
  std::vector<Ifd> ifds;
  std::vector<std::uint32_t> ifd_of_plane;  // [c * size_z + z]
};

StackReader::StackReader(const fs::path& path) : state_(std::make_unique<State>()) {
  State& s = *state_;
  StackInfo& info = s.info;
  info.path = path;

  std::error_code ec;
  if (!fs::exists(path, ec)) throw TiffError(path, "no such file");
  if (!fs::is_regular_file(path, ec)) throw TiffError(path, "not a regular file");
  const std::uint64_t file_size = fs::file_size(path, ec);
  if (ec) throw TiffError(path, "cannot get the file size: " + ec.message());
  check_signature(path, file_size);

  s.tiff = std::make_unique<detail::TiffHandle>(path, "rm");
  TIFF* tif = s.tiff->get();
  info.bigtiff = TIFFIsBigTIFF(tif);

  detail::IfdBoundsChecker bounds(path);
  std::string description;
  for (;;) {
    s.ifds.push_back(read_ifd(tif, file_size));
    if (const std::string problem = bounds.problem(s.ifds.back().offset); !problem.empty())
      throw TiffError(path, fmt::format("IFD {}: {}", s.ifds.size() - 1, problem));
    if (s.ifds.size() == 1) {
      char* text = nullptr;
      if (TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &text) && text) description = text;
    }
    if (s.ifds.size() >= kMaxIfds) throw TiffError(path, fmt::format("more than {} IFDs", kMaxIfds));
    s.tiff->clear_error();
    if (TIFFReadDirectory(tif) != 1) {
      if (!s.tiff->last_error().empty())
        s.tiff->fail(fmt::format("cannot read IFD {} (the file may be truncated or corrupt)", s.ifds.size()));
      // libtiff also stops quietly at a loop; a chain that goes on is not a complete read.
      if (const std::uint64_t next = bounds.next_offset(s.ifds.back().offset); next != 0) {
        const auto seen = std::find_if(s.ifds.begin(), s.ifds.end(), [&](const Ifd& d) { return d.offset == next; });
        if (seen != s.ifds.end())
          throw TiffError(path, fmt::format("the IFD chain loops: IFD {} points back to IFD {}", s.ifds.size() - 1,
                                            seen - s.ifds.begin()));
        throw TiffError(path, fmt::format("IFD {} points to a next IFD at byte {} that cannot be read",
                                          s.ifds.size() - 1, next));
      }
      break;
    }
  }
  const std::size_t ifd_count = s.ifds.size();

  int size_z = 0, size_c = 0;
  std::vector<std::uint32_t> map;
  std::vector<std::optional<double>> positions;
  std::vector<std::string> names;
  const Ifd& first = s.ifds.front();

  try {
    if (detail::looks_like_ome_xml(description)) {
      info.kind = StackKind::Ome;
      const detail::ParsedOme ome = detail::parse_ome_xml(description, path.filename().string());
      if (ome.size_time != 1)
        throw std::runtime_error(fmt::format("OME SizeT={}: time series are not supported, only z-stacks", ome.size_time));
      if (ome.pixel_type != "uint8" && ome.pixel_type != "uint16")
        throw std::runtime_error(
            fmt::format("OME pixel Type \"{}\" is not supported (only uint8 and uint16)", ome.pixel_type));
      size_z = ome.size_z;
      size_c = ome.size_c;
      for (int c = 0; c < size_c; ++c)
        for (int z = 0; z < size_z; ++z) {
          const auto& ifd = ome.ifd_of_plane[static_cast<std::size_t>(c * size_z + z)];
          if (!ifd) throw std::runtime_error(fmt::format("OME-XML maps no IFD to plane TheZ={} TheC={}", z, c));
          if (*ifd >= ifd_count)
            throw std::runtime_error(fmt::format("OME TiffData maps plane TheZ={} TheC={} to IFD {}, but the file has {} IFDs",
                                                 z, c, *ifd, ifd_count));
          map.push_back(*ifd);
        }
      if (ome.size_x != first.width || ome.size_y != first.height)
        throw std::runtime_error(fmt::format("OME SizeX/SizeY {}x{} differ from the TIFF's {}x{}", ome.size_x,
                                             ome.size_y, first.width, first.height));
      info.voxel_um = {ome.physical_x_um, ome.physical_y_um, ome.physical_z_um};
      names = ome.channel_names;
      positions = ome.position_z_um;
      for (const auto& [key, value] : ome.pinhole_annotations)
        if (key == "complete" && value == "false") info.marked_incomplete = true;
      info.recorded_measurement = ome.channel_measurement;
      info.optics = ome.channel_optics;
    } else if (detail::is_imagej_description(description)) {
      info.kind = StackKind::ImageJ;
      const detail::ImageJDescription ij = detail::parse_imagej_description(description);
      const long long images = ij.integer("images").value_or(static_cast<long long>(ifd_count));
      const long long channels = ij.integer("channels").value_or(1);
      long long slices = ij.integer("slices").value_or(0);
      const long long frames = ij.integer("frames").value_or(1);
      if (slices == 0) slices = channels >= 1 && frames >= 1 ? images / (channels * frames) : 0;
      if (channels < 1 || slices < 1 || frames < 1 || channels * slices * frames != images)
        throw std::runtime_error(fmt::format(
            "ImageJ description: channels={} slices={} frames={} do not multiply to images={}", channels, slices,
            frames, images));
      if (frames > 1)
        throw std::runtime_error(fmt::format("ImageJ description: frames={}: time series are not supported, only z-stacks", frames));
      if (static_cast<std::size_t>(images) > ifd_count)
        throw std::runtime_error(fmt::format(
            "ImageJ description declares {} images but the file has {} IFDs (ImageJ's single-IFD layout for "
            "stacks over 4 GiB is not supported)",
            images, ifd_count));
      size_z = static_cast<int>(slices);
      size_c = static_cast<int>(channels);
      // ImageJ hyperstacks store channels fastest, then slices.
      for (int c = 0; c < size_c; ++c)
        for (int z = 0; z < size_z; ++z) map.push_back(static_cast<std::uint32_t>(z * size_c + c));
      std::optional<double> um_per_unit;
      if (const auto unit = ij.text("unit")) um_per_unit = detail::micrometres_per(*unit);
      else um_per_unit = um_per_resolution_unit(first.resolution_unit);
      info.voxel_um.x = pixel_um_from_resolution(first.x_resolution, um_per_unit);
      info.voxel_um.y = pixel_um_from_resolution(first.y_resolution, um_per_unit);
      if (const auto spacing = ij.number("spacing"); spacing && um_per_unit && *spacing > 0)
        info.voxel_um.z = *spacing * *um_per_unit;
    } else {
      info.kind = StackKind::Plain;
      size_z = static_cast<int>(ifd_count);
      size_c = 1;
      for (std::size_t i = 0; i < ifd_count; ++i) map.push_back(static_cast<std::uint32_t>(i));
      if (const auto shaped = detail::parse_tifffile_shaped(description, ifd_count, first.width, first.height)) {
        size_z = shaped->size_z;
        size_c = shaped->size_c;
        map.assign(shaped->page_of_plane.begin(), shaped->page_of_plane.end());
      }
      const auto um_per_unit = um_per_resolution_unit(first.resolution_unit);
      info.voxel_um.x = pixel_um_from_resolution(first.x_resolution, um_per_unit);
      info.voxel_um.y = pixel_um_from_resolution(first.y_resolution, um_per_unit);
    }
  } catch (const TiffError&) {
    throw;
  } catch (const std::exception& e) {
    throw TiffError(path, e.what());
  }

  // Every plane the stack uses must be one grey-scale image of one size.
  const Ifd& ref = s.ifds[map.front()];
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Ifd& d = s.ifds[map[i]];
    const auto problem = [&](const std::string& what) {
      return TiffError(path, fmt::format("IFD {}: {}", map[i], what));
    };
    if (d.samples != 1)
      throw problem(fmt::format("{} samples per pixel (RGB or multi-sample); only grey-scale images are supported", d.samples));
    if (d.sample_format == SAMPLEFORMAT_IEEEFP) throw problem(fmt::format("{}-bit floating-point samples are not supported", d.bits));
    if (d.sample_format == SAMPLEFORMAT_INT) throw problem(fmt::format("{}-bit signed samples are not supported", d.bits));
    if (d.sample_format != SAMPLEFORMAT_UINT) throw problem(fmt::format("sample format {} is not supported", d.sample_format));
    if (d.bits != 8 && d.bits != 16) throw problem(fmt::format("{} bits per sample; only 8 and 16 are supported", d.bits));
    if (d.photometric && *d.photometric != PHOTOMETRIC_MINISBLACK) {
      const std::string kind = *d.photometric == PHOTOMETRIC_MINISWHITE ? "min-is-white"
                               : *d.photometric == PHOTOMETRIC_PALETTE  ? "palette"
                                                                        : fmt::format("{}", *d.photometric);
      throw problem(fmt::format("photometric interpretation {} is not supported (only min-is-black)", kind));
    }
    if (!TIFFIsCODECConfigured(d.compression))
      throw problem(fmt::format("compression {} cannot be decoded by this libtiff", d.compression));
    if (d.width != ref.width || d.height != ref.height || d.bits != ref.bits)
      throw problem(fmt::format("plane is {}x{} {}-bit, but the stack's first plane (IFD {}) is {}x{} {}-bit", d.width,
                                d.height, d.bits, map.front(), ref.width, ref.height, ref.bits));
    if (d.tiled && (d.tile_width == 0 || d.tile_height == 0)) throw problem("tile size is zero");
    if (!d.data_problem.empty()) throw problem(d.data_problem);
  }

  info.size_x = ref.width;
  info.size_y = ref.height;
  info.size_z = size_z;
  info.size_c = size_c;
  info.format = ref.bits == 16 ? drivers::PixelFormat::Mono16 : drivers::PixelFormat::Mono8;
  names.resize(static_cast<std::size_t>(size_c));
  info.channel_names = std::move(names);
  positions.resize(static_cast<std::size_t>(size_z) * static_cast<std::size_t>(size_c));
  info.position_z_um = std::move(positions);
  info.recorded_measurement.resize(static_cast<std::size_t>(size_c));
  info.optics.resize(static_cast<std::size_t>(size_c));
  s.ifd_of_plane = std::move(map);
}

StackReader::~StackReader() = default;
StackReader::StackReader(StackReader&&) noexcept = default;
StackReader& StackReader::operator=(StackReader&&) noexcept = default;

const StackInfo& StackReader::info() const { return state_->info; }

drivers::Frame StackReader::read_plane(int c, int z) {
  State& s = *state_;
  const StackInfo& info = s.info;
  if (c < 0 || c >= info.size_c || z < 0 || z >= info.size_z)
    throw std::out_of_range(fmt::format("{}: plane c={} z={} outside {} channels x {} slices", info.path.string(), c,
                                        z, info.size_c, info.size_z));
  const std::uint32_t ifd_index = s.ifd_of_plane[static_cast<std::size_t>(c * info.size_z + z)];
  const Ifd& d = s.ifds[ifd_index];
  TIFF* tif = s.tiff->get();
  const std::string where = fmt::format("plane c={} z={} (IFD {})", c, z, ifd_index);
  s.tiff->clear_error();
  s.tiff->check(TIFFSetSubDirectory(tif, d.offset) == 1, where + ": cannot read its directory");

  drivers::Frame frame;
  frame.width = info.size_x;
  frame.height = info.size_y;
  frame.format = info.format;
  frame.pixels.resize(frame.expected_bytes());
  const std::size_t bpp = drivers::bytes_per_pixel(info.format);
  const std::size_t row_bytes = std::size_t{info.size_x} * bpp;

  if (d.tiled) {
    const tmsize_t tile_bytes = TIFFTileSize(tif);
    const std::size_t tile_row_bytes = std::size_t{d.tile_width} * bpp;
    if (tile_bytes <= 0 || static_cast<std::size_t>(tile_bytes) < tile_row_bytes * d.tile_height)
      s.tiff->fail(where + ": inconsistent tile size");
    std::vector<std::uint8_t> tile(static_cast<std::size_t>(tile_bytes));
    for (std::uint32_t ty = 0; ty < info.size_y; ty += d.tile_height)
      for (std::uint32_t tx = 0; tx < info.size_x; tx += d.tile_width) {
        const ttile_t t = TIFFComputeTile(tif, tx, ty, 0, 0);
        if (TIFFReadEncodedTile(tif, t, tile.data(), tile_bytes) != tile_bytes)
          s.tiff->fail(fmt::format("{}: cannot decode tile {}", where, t));
        const std::uint32_t rows = std::min(d.tile_height, info.size_y - ty);
        const std::size_t cols_bytes = std::size_t{std::min(d.tile_width, info.size_x - tx)} * bpp;
        for (std::uint32_t r = 0; r < rows; ++r)
          std::memcpy(frame.pixels.data() + (ty + r) * row_bytes + tx * bpp, tile.data() + r * tile_row_bytes, cols_bytes);
      }
  } else {
    const std::uint32_t rps = std::clamp<std::uint32_t>(d.rows_per_strip, 1, info.size_y);
    for (std::uint32_t row = 0, strip = 0; row < info.size_y; row += rps, ++strip) {
      const std::uint32_t rows = std::min(rps, info.size_y - row);
      const auto want = static_cast<tmsize_t>(rows * row_bytes);
      if (TIFFReadEncodedStrip(tif, strip, frame.pixels.data() + row * row_bytes, want) != want)
        s.tiff->fail(fmt::format("{}: cannot decode strip {}", where, strip));
    }
  }

  frame.meta.channel = info.channel_names[static_cast<std::size_t>(c)];
  frame.meta.channel_index = c;
  frame.meta.grid_index = z;
  frame.meta.pass_slice = z;
  const double position = info.plane_position_z_um(c, z).value_or(0.0);
  frame.meta.z_readback_um = position;
  frame.meta.z_commanded_um = position;
  return frame;
}

}  // namespace pinhole::acquisition
