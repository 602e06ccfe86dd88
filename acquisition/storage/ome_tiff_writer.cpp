#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"

#include <fmt/format.h>
#include <tiffio.h>

#include <unistd.h>

#include <algorithm>
#include <stdexcept>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "ifd_chain.hpp"
#include "ome_instrument.hpp"
#include "ome_xml.hpp"
#include "partial_journal.hpp"
#include "pinhole/acquisition/storage/crash_point.hpp"
#include "pinhole/acquisition/storage/durable_file.hpp"
#include "stack_finalize.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "stack_partition.hpp"
#include "tiff_handle.hpp"

namespace pinhole::acquisition {
namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kStripTargetBytes = 256 * 1024;
constexpr std::uint64_t kIfdBytes = 1024;        // one plane's directory and its tag data, generously
constexpr std::uint64_t kXmlBytesPerPlane = 512;  // TiffData + Plane elements
constexpr double kUmPerCm = 1e4;

std::string pixel_type(drivers::PixelFormat f) { return f == drivers::PixelFormat::Mono16 ? "uint16" : "uint8"; }

std::string join_planes(const std::vector<PlaneIndex>& planes) {
  std::string s;
  for (const PlaneIndex& p : planes) s += fmt::format("{}{}:{}", s.empty() ? "" : ",", p.z, p.c);
  return s;
}

std::uint32_t strip_rows(const StackLayout& L) {
  const std::uint64_t row_bytes = L.bytes_per_plane() / L.height;
  return static_cast<std::uint32_t>(std::clamp<std::uint64_t>(kStripTargetBytes / row_bytes, 1, L.height));
}

// The tags of every plane; the same in the acquisition-order file and the z-order copy.
bool set_plane_tags(TIFF* tif, const StackLayout& L, const OmeTiffWriterOptions& options) {
  const bool wide = L.format == drivers::PixelFormat::Mono16;
  const bool ok = TIFFSetField(tif, TIFFTAG_SUBFILETYPE, 0) && TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, L.width) &&
                  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, L.height) &&
                  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, wide ? 16 : 8) &&
                  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1) &&
                  TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_UINT) &&
                  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK) &&
                  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) &&
                  TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, strip_rows(L)) &&
                  // Centimetres, because ImageJ's plain TIFF reader turns a pixel size in cm
                  // into µm; with unit "none" it would show no unit at all.
                  TIFFSetField(tif, TIFFTAG_XRESOLUTION, kUmPerCm / L.pixel_x_um) &&
                  TIFFSetField(tif, TIFFTAG_YRESOLUTION, kUmPerCm / L.pixel_y_um) &&
                  TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, RESUNIT_CENTIMETER) &&
                  TIFFSetField(tif, TIFFTAG_SOFTWARE, options.software.c_str());
  switch (options.compression) {
    case TiffCompression::None:
      return ok && TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
    case TiffCompression::Lzw:
      return ok && TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_LZW) &&
             TIFFSetField(tif, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
    case TiffCompression::Deflate:
      return ok && TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE) &&
             TIFFSetField(tif, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
  }
  return false;
}

// Writes the planes of `from` (its IFDs at `offsets`, given in the final order)
// into a new file `to`, strips copied as they are (no decoding), the OME-XML in
// the first IFD. ImageJ's reader streams through a stack and stops with
// "Unexpected image offset" unless the pixel data of successive IFDs lie at
// increasing offsets, so relinking the IFDs alone is not enough.
void copy_in_order(const fs::path& from, const fs::path& to, const std::vector<std::uint64_t>& offsets, bool bigtiff,
                   const StackLayout& L, const OmeTiffWriterOptions& options, const std::string& xml) {
  // "c": no strip chopping, or libtiff splits a one-strip plane into 8 KiB virtual
  // strips and the raw copy would write more strips than RowsPerStrip allows.
  detail::TiffHandle src(from, "rmc");
  detail::TiffHandle dst(to, bigtiff ? "w8m" : "wm");
  std::vector<std::uint8_t> strip;
  for (std::size_t k = 0; k < offsets.size(); ++k) {
    src.check(TIFFSetSubDirectory(src.get(), offsets[k]) == 1, fmt::format("cannot reread the IFD at byte {}", offsets[k]));
    dst.check(set_plane_tags(dst.get(), L, options), "cannot set the tags of the z-ordered file");
    if (k == 0) dst.check(TIFFSetField(dst.get(), TIFFTAG_IMAGEDESCRIPTION, xml.c_str()) == 1, "cannot set the OME-XML");
    const std::uint32_t strips = TIFFNumberOfStrips(src.get());
    for (std::uint32_t i = 0; i < strips; ++i) {
      const std::uint64_t bytes = TIFFGetStrileByteCount(src.get(), i);
      strip.resize(static_cast<std::size_t>(bytes));
      const auto n = static_cast<tmsize_t>(bytes);
      src.check(TIFFReadRawStrip(src.get(), i, strip.data(), n) == n, fmt::format("cannot reread strip {} of plane {}", i, k));
      dst.check(TIFFWriteRawStrip(dst.get(), i, strip.data(), n) == n, fmt::format("cannot write strip {} of plane {}", i, k));
    }
    dst.check(TIFFWriteDirectory(dst.get()) == 1, fmt::format("cannot write the directory of plane {}", k));
  }
  dst.close();
}

}  // namespace

namespace detail {

ClosedStack finalize_stack(const fs::path& partial, const fs::path& final_path, const StackLayout& L,
                           const OmeTiffWriterOptions& options, bool bigtiff, const std::vector<PartialPlane>& records,
                           const FinalizeNote& note) {
  ClosedStack result;
  result.bigtiff = bigtiff;
  std::vector<int> slot(static_cast<std::size_t>(L.plane_count()), -1);
  const auto key = [&](int z, int c) { return static_cast<std::size_t>(z) * L.size_c + c; };
  for (std::size_t i = 0; i < records.size(); ++i) slot[key(records[i].index.z, records[i].index.c)] = static_cast<int>(i);
  if (records.empty()) {
    // A TIFF cannot have zero images; say so through the result, leave nothing behind.
    std::error_code ec;
    fs::remove(partial, ec);
    detail::StackPartition empty = detail::partition_planes(L.size_z, L.size_c, std::vector<bool>(slot.size(), false));
    result.missing = std::move(empty.missing);
    std::sort(result.missing.begin(), result.missing.end());
    return result;
  }

  std::vector<bool> present(slot.size());
  for (std::size_t i = 0; i < slot.size(); ++i) present[i] = slot[i] >= 0;
  const detail::StackPartition part = detail::partition_planes(L.size_z, L.size_c, present);

  // Final IFD order: the main image in z order, then the set-aside planes by channel.
  std::vector<std::uint64_t> order;
  const auto record_of = [&](PlaneIndex p) -> const PartialPlane& {
    return records[static_cast<std::size_t>(slot[key(p.z, p.c)])];
  };
  const auto make_plane = [&](PlaneIndex p, int the_z, int the_c) {
    const PartialPlane& r = record_of(p);
    order.push_back(r.ifd_offset);
    detail::OmePlane plane;
    plane.the_z = the_z;
    plane.the_c = the_c;
    plane.ifd = static_cast<std::uint32_t>(order.size() - 1);
    plane.position_z_um = r.meta.z_readback_um;
    plane.delta_t_s = r.meta.scan_time_s;
    plane.exposure_us = r.meta.exposure_us;
    return plane;
  };
  const detail::StackInstrument instrument = detail::instrument_of(records, L.size_c);
  const auto make_channel = [&](int c) {
    const StackChannel& ch = L.channels[static_cast<std::size_t>(c)];
    return detail::OmeChannel{ch.name, ch.fluor, ch.excitation_nm, ch.emission_nm,
                              instrument.channel_settings[static_cast<std::size_t>(c)], ch.measurement};
  };

  detail::OmeDocument doc;
  doc.creator = options.software;
  if (!instrument.instrument.empty()) doc.instrument = instrument.instrument;
  detail::OmeImage main;
  main.name = L.image_name;
  main.acquisition_date = L.acquisition_date;
  main.size_x = L.width;
  main.size_y = L.height;
  main.size_z = part.size_z;
  main.size_c = static_cast<int>(part.channels.size());
  main.pixel_type = pixel_type(L.format);
  main.dimension_order = "XYCZT";
  main.physical_x_um = L.pixel_x_um;
  main.physical_y_um = L.pixel_y_um;
  main.physical_z_um = L.step_z_um;
  main.objective = instrument.objective;
  for (int c : part.channels) main.channels.push_back(make_channel(c));
  for (const PlaneIndex& p : part.in_stack) {
    const auto the_c = std::find(part.channels.begin(), part.channels.end(), p.c) - part.channels.begin();
    main.planes.push_back(make_plane(p, p.z - part.first_z, static_cast<int>(the_c)));
  }
  std::string description = L.description.value_or("");
  if (note.interrupted) {
    if (!description.empty()) description += "\n";
    description += fmt::format(
        "Recovered from {} after the writing process was interrupted (crash, kill or power loss): only planes "
        "that were completely written and pass their CRC-32 check are included.",
        note.recovered_from);
  }
  if (!part.complete) {
    if (!description.empty()) description += "\n";
    description += fmt::format(
        "Incomplete scan: this image holds grid positions {}..{} of the planned 0..{} for {} of {} channels; "
        "other acquired planes are in the images that follow, {} planned planes were never acquired.",
        part.first_z, part.first_z + part.size_z - 1, L.size_z - 1, part.channels.size(), L.size_c,
        part.missing.size());
  }
  if (!description.empty()) main.description = description;
  doc.images.push_back(std::move(main));

  std::vector<PlaneIndex> set_aside;
  for (int c = 0; c < L.size_c; ++c) {
    const auto& planes = part.set_aside[static_cast<std::size_t>(c)];
    if (planes.empty()) continue;
    detail::OmeImage extra;
    const std::string& name = L.channels[static_cast<std::size_t>(c)].name;
    extra.name = fmt::format("{} [set aside: {}]", L.image_name, name);
    extra.description = fmt::format(
        "Planes of channel {} acquired outside the complete z range of the first image; "
        "their z spacing is not uniform, see each Plane's PositionZ. Grid indices: {}.",
        name, [&] {
          std::string g;
          for (const PlaneIndex& p : planes) g += fmt::format("{}{}", g.empty() ? "" : ",", p.z);
          return g;
        }());
    extra.size_x = L.width;
    extra.size_y = L.height;
    extra.size_z = static_cast<int>(planes.size());
    extra.size_c = 1;
    extra.pixel_type = pixel_type(L.format);
    extra.dimension_order = "XYZCT";
    extra.physical_x_um = L.pixel_x_um;
    extra.physical_y_um = L.pixel_y_um;
    extra.objective = instrument.objective;
    extra.channels.push_back(make_channel(c));
    for (std::size_t i = 0; i < planes.size(); ++i) extra.planes.push_back(make_plane(planes[i], static_cast<int>(i), 0));
    set_aside.insert(set_aside.end(), planes.begin(), planes.end());
    doc.images.push_back(std::move(extra));
  }

  std::vector<PlaneIndex> acquired;
  for (const PartialPlane& r : records) acquired.push_back(r.index);
  std::sort(acquired.begin(), acquired.end());
  doc.annotations = {
      {"complete", part.complete ? "true" : "false"},
      {"planned_size_z", std::to_string(L.size_z)},
      {"planned_size_c", std::to_string(L.size_c)},
      {"first_grid_index", std::to_string(part.first_z)},
      {"planes_acquired", std::to_string(records.size())},
      {"set_aside_planes", join_planes(set_aside)},
      {"missing_planes", join_planes(part.missing)},
  };
  if (note.interrupted) {
    doc.annotations.push_back({"interrupted", "true"});
    doc.annotations.push_back({"recovered_planes", join_planes(acquired)});
  }

  const std::string xml = detail::to_ome_xml(doc);
  // Always a fresh copy, even when the planes are already in z order: rewriting
  // the first directory in place needs libtiff's "r+" mode, which always chops
  // a one-strip plane into 8 KiB virtual strips and would write those back, so
  // the first page would differ from the rest and tifffile refuses the series.
  fs::path ordered = final_path;
  ordered += ".zorder.partial";
  try {
    copy_in_order(partial, ordered, order, bigtiff, L, options, xml);
    sync_path(ordered);
  } catch (...) {
    std::error_code ignored;
    fs::remove(ordered, ignored);  // the acquisition-order partial file still holds every plane
    throw;
  }
  std::error_code ec;
  fs::rename(ordered, final_path, ec);
  if (ec) throw TiffError(final_path, fmt::format("cannot rename {} to it: {}", ordered.string(), ec.message()));
  const fs::path dir = final_path.parent_path().empty() ? fs::path(".") : final_path.parent_path();
  sync_path(dir);
  crash_point("stack-renamed");
  fs::remove(partial, ec);  // the final file now holds every plane it held
  sync_path(dir);
  crash_point("partial-removed");

  result.path = final_path;
  result.complete = part.complete;
  result.first_grid_index = part.first_z;
  result.size_z = part.size_z;
  result.size_c = static_cast<int>(part.channels.size());
  result.channels = part.channels;
  result.in_stack = part.in_stack;
  result.set_aside = std::move(set_aside);
  std::sort(result.set_aside.begin(), result.set_aside.end());
  result.missing = part.missing;
  std::sort(result.missing.begin(), result.missing.end());
  return result;
}

}  // namespace detail

std::uint64_t estimated_file_bytes(const StackLayout& layout, TiffCompression compression) {
  // LZW can grow incompressible data by up to half; deflate by a fraction of a percent.
  const double growth = compression == TiffCompression::Lzw ? 1.5 : compression == TiffCompression::Deflate ? 1.01 : 1.0;
  const auto planes = static_cast<std::uint64_t>(std::max(0, layout.plane_count()));
  const auto pixels = static_cast<std::uint64_t>(static_cast<double>(layout.bytes_per_plane()) * growth);
  // Each pair an <M K="..."> element, escaped at most 6-fold; a value counts as
  // at least 80 characters (three shortest doubles and commas fit), so the
  // estimate does not move with the numbers a plan happens to give.
  std::uint64_t annotations = 0;
  for (const StackChannel& c : layout.channels)
    for (const auto& [key, value] : c.measurement)
      annotations += 64 + 6 * (key.size() + std::max<std::size_t>(value.size(), 80));
  const std::uint64_t xml = 4096 + planes * kXmlBytesPerPlane + layout.channels.size() * 512 + annotations +
                            (layout.description ? layout.description->size() * 2 : 0);
  // The close() rewrite appends a second copy of the first directory and the XML.
  return 16 + planes * (pixels + kIfdBytes) + 2 * (xml + kIfdBytes);
}

bool needs_bigtiff(const StackLayout& layout, TiffCompression compression, std::uint64_t classic_limit_bytes) {
  return estimated_file_bytes(layout, compression) > classic_limit_bytes;
}

bool writes_bigtiff(const StackLayout& layout, const OmeTiffWriterOptions& options) {
  switch (options.bigtiff) {
    case BigTiffMode::Always: return true;
    case BigTiffMode::Never: return false;
    case BigTiffMode::Auto: return needs_bigtiff(layout, options.compression, options.classic_limit_bytes);
  }
  return false;
}

struct OmeTiffWriter::State {
  fs::path path;
  fs::path partial;
  StackLayout layout;
  OmeTiffWriterOptions options;
  bool bigtiff = false;
  std::unique_ptr<detail::TiffHandle> tiff;
  std::vector<int> slot;  // [z * size_c + c] -> index into `records`, -1 if not written
  std::vector<detail::PartialPlane> records;  // acquisition order == IFD order in the partial file
  bool closed = false;
  bool failed = false;

  std::size_t key(int z, int c) const { return static_cast<std::size_t>(z) * layout.size_c + c; }
};

OmeTiffWriter::OmeTiffWriter(fs::path path, StackLayout layout, OmeTiffWriterOptions options)
    : state_(std::make_unique<State>()) {
  validate(layout);
  State& s = *state_;
  s.path = std::move(path);
  s.partial = s.path;
  s.partial += ".partial";
  s.layout = std::move(layout);
  s.options = std::move(options);
  s.bigtiff = writes_bigtiff(s.layout, s.options);
  // Never refuses what classic TIFF cannot address, whatever the test threshold says.
  if (s.options.bigtiff == BigTiffMode::Never && needs_bigtiff(s.layout, s.options.compression))
    throw std::invalid_argument(
        fmt::format("{}: the stack needs about {} bytes, more than classic TIFF holds; allow BigTIFF",
                    s.path.string(), estimated_file_bytes(s.layout, s.options.compression)));
  s.slot.assign(static_cast<std::size_t>(s.layout.plane_count()), -1);
  // "m": no memory mapping, so a full disk shows up as a write error, not SIGBUS.
  s.tiff = std::make_unique<detail::TiffHandle>(s.partial, s.bigtiff ? "w8m" : "wm");
  crash_point("partial-opened");
}

OmeTiffWriter::~OmeTiffWriter() = default;  // TiffHandle closes without throwing; the partial file stays
OmeTiffWriter::OmeTiffWriter(OmeTiffWriter&&) noexcept = default;
OmeTiffWriter& OmeTiffWriter::operator=(OmeTiffWriter&&) noexcept = default;

void OmeTiffWriter::write(const drivers::Frame& frame) {
  State& s = *state_;
  const StackLayout& L = s.layout;
  if (s.closed) throw std::logic_error(s.path.string() + ": write() after close()");
  if (s.failed) throw std::logic_error(s.path.string() + ": write() after an earlier write failed");

  const auto reject = [&](const std::string& why) {
    throw std::invalid_argument(fmt::format("{}: frame (z={}, c={}) rejected: {}", s.path.string(),
                                            frame.meta.grid_index, frame.meta.channel_index, why));
  };
  if (frame.width != L.width || frame.height != L.height)
    reject(fmt::format("size {}x{} differs from the stack's {}x{}", frame.width, frame.height, L.width, L.height));
  if (frame.format != L.format)
    reject(fmt::format("pixel format {} differs from the stack's {}", to_string(frame.format), to_string(L.format)));
  if (frame.pixels.size() != L.bytes_per_plane())
    reject(fmt::format("{} pixel bytes, expected {}", frame.pixels.size(), L.bytes_per_plane()));
  const int z = frame.meta.grid_index;
  const int c = frame.meta.channel_index;
  if (z < 0 || z >= L.size_z) reject(fmt::format("grid index outside 0..{}", L.size_z - 1));
  if (c < 0 || c >= L.size_c) reject(fmt::format("channel index outside 0..{}", L.size_c - 1));
  const std::string& expected_name = L.channels[static_cast<std::size_t>(c)].name;
  if (!frame.meta.channel.empty() && frame.meta.channel != expected_name)
    reject(fmt::format("channel \"{}\" but channel index {} is \"{}\"", frame.meta.channel, c, expected_name));
  if (s.slot[s.key(z, c)] >= 0) reject("this plane was already written");

  TIFF* tif = s.tiff->get();
  const std::uint32_t rows_per_strip = strip_rows(L);
  const std::uint64_t row_bytes = L.bytes_per_plane() / L.height;
  s.failed = true;  // until this plane is fully on disk
  s.tiff->check(set_plane_tags(tif, L, s.options), fmt::format("cannot set the tags of plane z={} c={}", z, c));
  detail::JournalEntry entry;
  if (s.records.empty()) entry.layout = L;
  entry.compression = s.options.compression;
  entry.index = {z, c};
  entry.meta = frame.meta;
  entry.meta.channel = expected_name;
  entry.crc32 = detail::pixel_crc32(frame.pixels.data(), frame.pixels.size());
  const std::string journal = detail::to_journal(entry);
  s.tiff->check(TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, journal.c_str()) == 1,
                fmt::format("cannot describe plane z={} c={}", z, c));

  // libtiff may byte-swap or predict in place, so it gets a copy of each strip.
  std::vector<std::uint8_t> strip;
  for (std::uint32_t row = 0, index = 0; row < L.height; row += rows_per_strip, ++index) {
    const std::uint32_t rows = std::min(rows_per_strip, L.height - row);
    const auto begin = frame.pixels.begin() + static_cast<std::ptrdiff_t>(row * row_bytes);
    strip.assign(begin, begin + static_cast<std::ptrdiff_t>(rows * row_bytes));
    const tmsize_t n = static_cast<tmsize_t>(strip.size());
    s.tiff->check(TIFFWriteEncodedStrip(tif, index, strip.data(), n) == n,
                  fmt::format("cannot write plane z={} c={}", z, c));
  }
  s.tiff->check(TIFFWriteDirectory(tif) == 1, fmt::format("cannot write the directory of plane z={} c={}", z, c));
  // The plane and the link to it reach the disk before the next one starts, so
  // after power loss at most the plane being written is lost (recovery checks its CRC).
  if (s.options.sync_each_plane && ::fdatasync(TIFFFileno(tif)) != 0)
    throw TiffError(s.partial, fmt::format("cannot sync plane z={} c={} to disk: {}", z, c, std::strerror(errno)));
  s.failed = false;

  s.slot[s.key(z, c)] = static_cast<int>(s.records.size());
  s.records.push_back({{z, c}, entry.meta, 0});
}

ClosedStack OmeTiffWriter::close() {
  State& s = *state_;
  const StackLayout& L = s.layout;
  if (s.closed) throw std::logic_error(s.path.string() + ": close() called twice");
  s.closed = true;
  if (s.failed) {
    s.tiff.reset();  // its flush may fail again (disk still full); the good planes are already on disk
  } else {
    s.tiff->close();
    s.tiff.reset();
  }

  if (s.records.empty()) {
    return detail::finalize_stack(s.partial, s.path, L, s.options, s.bigtiff, s.records, {});
  }
  // After a failed write libtiff may have flushed a broken directory after the
  // good ones; only the planes that were fully written count.
  const std::vector<std::uint64_t> acquired = detail::read_ifd_chain(s.partial, s.records.size());
  if (acquired.size() != s.records.size())
    throw TiffError(s.partial, fmt::format("holds {} IFDs, but {} planes were written", acquired.size(), s.records.size()));
  for (std::size_t i = 0; i < acquired.size(); ++i) s.records[i].ifd_offset = acquired[i];
  return detail::finalize_stack(s.partial, s.path, L, s.options, s.bigtiff, s.records, {});
}

bool OmeTiffWriter::has_plane(int z, int c) const {
  const State& s = *state_;
  if (z < 0 || z >= s.layout.size_z || c < 0 || c >= s.layout.size_c) return false;
  return s.slot[s.key(z, c)] >= 0;
}
int OmeTiffWriter::planes_written() const { return static_cast<int>(state_->records.size()); }
bool OmeTiffWriter::bigtiff() const { return state_->bigtiff; }
const fs::path& OmeTiffWriter::path() const { return state_->path; }
const fs::path& OmeTiffWriter::partial_path() const { return state_->partial; }
const StackLayout& OmeTiffWriter::layout() const { return state_->layout; }

}  // namespace pinhole::acquisition
