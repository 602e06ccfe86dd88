#include "pinhole/acquisition/engine/stack_writer_sink.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/acquisition/engine/measure_sink.hpp"
#include "pinhole/acquisition/report/recorded_settings.hpp"
#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "pinhole/processing/disk_full.hpp"

namespace pinhole::acquisition {

std::string blur_sigma_source(const ChannelPlan& channel) {
  if (channel.blur_from_instrument_psf) return "instrument-psf";
  return channel.measure_settings.blur_sigma_um ? "plan" : "none";
}

StackLayout stack_layout_of(const ScanPlan& plan, double pixel_um) {
  const ChannelPlan& first = plan.channels.front();
  StackLayout layout;
  layout.width = first.detector.roi.width;
  layout.height = first.detector.roi.height;
  layout.format = first.detector.format;
  layout.size_z = plan.grid.slices;
  layout.size_c = static_cast<int>(plan.channels.size());
  layout.pixel_x_um = pixel_um;
  layout.pixel_y_um = pixel_um;
  layout.step_z_um = plan.grid.step_um;
  for (int i = 0; i < static_cast<int>(plan.channels.size()); ++i) {
    const ChannelPlan& c = plan.channels[static_cast<std::size_t>(i)];
    layout.channels.push_back({c.name, c.dye.name, c.light.laser_line_nm, c.dye.emission.peak_nm});
    if (c.measure) {
      KeyValues& record = layout.channels.back().measurement;
      record = recorded_settings_pairs(live_measure_settings(plan, i), blur_sigma_source(c));
      // A chondron plan's corrections, so that re-measuring applies them too.
      const auto& ch = plan.chondron;
      if (ch && (c.name == ch->cell || c.name == ch->capsule)) {
        const auto threads = record.back();  // written last
        record.pop_back();
        if (ch->unmixing) {
          record.emplace_back("unmix_matrix", std::filesystem::absolute(ch->unmixing->source).string());
        }
        if (ch->bleach_normalisation) record.emplace_back("bleach_passes", std::to_string(plan.passes.count));
        record.push_back(threads);
      }
    }
  }
  layout.image_name = plan.name;
  if (!plan.description.empty()) layout.description = plan.description;
  return layout;
}

bool plan_needs_bigtiff(const ScanPlan& plan, std::uint64_t classic_limit_bytes) {
  // The size does not depend on the calibration.
  return needs_bigtiff(stack_layout_of(plan, 1.0), TiffCompression::None, classic_limit_bytes);
}

std::uint64_t planned_scan_bytes(const ScanPlan& plan, double pixel_um) {
  return 2 * estimated_file_bytes(stack_layout_of(plan, pixel_um), TiffCompression::None) + kReportReserveBytes +
         measure_spill_bytes(plan);
}

StackWriterSink::StackWriterSink(std::filesystem::path path, const ScanPlan& plan, double pixel_um,
                                 OmeTiffWriterOptions options)
    : writer_(std::make_unique<OmeTiffWriter>(std::move(path), stack_layout_of(plan, pixel_um), std::move(options))) {}

bool StackWriterSink::bigtiff() const { return writer_->bigtiff(); }

StackWriterSink::~StackWriterSink() = default;

const std::filesystem::path& StackWriterSink::partial_path() const { return writer_->partial_path(); }

namespace {
// Whether a failed write was for want of space: errno from the write(2) that
// failed, or (libtiff may have made other calls since) a file system that has
// no room left for one more plane.
// The error to report then, or 0 when the failure was something else.
int out_of_space(int error, const std::filesystem::path& file, std::uint64_t plane_bytes) {
  if (processing::is_out_of_space(error)) return error;
  std::error_code ec;
  const auto space = std::filesystem::space(file.parent_path(), ec);
  return !ec && space.available < plane_bytes ? ENOSPC : 0;
}
}  // namespace

void StackWriterSink::consume(const FramePtr& frame) {
  try {
    writer_->write(*frame);
  } catch (const TiffError& e) {
    // errno is set by the write(2) libtiff's failure came from.
    if (const int error = out_of_space(errno, writer_->partial_path(), frame->pixels.size())) {
      throw processing::DiskFull(fmt::format("disk full ({}): {}; the {} planes before it are kept in {}",
                                           std::strerror(error), e.what(), planes_written_,
                                           writer_->partial_path().string()));
    }
    throw;
  }
  last_plane_bytes_ = frame->pixels.size();
  ++planes_written_;
}

void StackWriterSink::finish(ScanState state) {
  // Whatever the outcome, the planes taken are finalised into a readable stack.
  ClosedStack closed;
  try {
    closed = writer_->close();
  } catch (const TiffError& e) {
    if (const int error = out_of_space(errno, writer_->partial_path(), last_plane_bytes_)) {
      throw processing::DiskFull(fmt::format(
          "disk full ({}) while the stack was put in z order: {}; all {} planes are kept in {} (pinhole recover "
          "finishes it when there is room)",
          std::strerror(error), e.what(), planes_written_,
          writer_->partial_path().string()));
    }
    throw;
  }
  if (!closed.complete) {
    spdlog::warn("scan {}: stack {} holds {} of the planned planes ({} missing)", to_string(state),
                 closed.path.string(), closed.in_stack.size() + closed.set_aside.size(),
                 closed.missing.size());
  }
}

}  // namespace pinhole::acquisition
