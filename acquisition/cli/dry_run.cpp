#include "dry_run.hpp"

#include <fmt/format.h>

#include <string>

#include "pinhole/acquisition/engine/stack_writer_sink.hpp"
#include "pinhole/acquisition/plan/schedule.hpp"
#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"

namespace pinhole::cli {

void print_dry_run(std::FILE* out, const acquisition::ScanPlan& plan) {
  const auto schedule = acquisition::build_schedule(plan);
  const bool relative = plan.grid.relative_to_focus;
  std::fprintf(out, "plan %s (%s): %d slices, z %.4f..%.4f um%s, step %.4f um, %d pass(es), %s\n",
               plan.name.c_str(), plan.source.c_str(), plan.grid.slices, plan.grid.start_um,
               plan.grid.stop_um(),
               relative ? " from the focus (the stage position at scan start)" : "",
               plan.grid.step_um, plan.passes.count,
               plan.order == acquisition::ChannelOrder::FrameSequential ? "frame-sequential"
                                                                        : "stack-sequential");
  for (const auto& c : plan.channels) {
    const std::string timing = c.detector.pixel_dwell_us > 0
                                   ? fmt::format("dwell {:g} us", c.detector.pixel_dwell_us)
                                   : fmt::format("exposure {:g} us", c.detector.exposure_us);
    std::fprintf(
        out, "%s\n",
        fmt::format("channel {}: {}, laser {:g} nm at {:g} %, emission {:g}-{:g} nm, gain {:g}, "
                    "offset {:g}, {}, {}x{} {}, {} frame(s) {}, frame {:.3f} s",
                    c.name, c.dye.name, c.light.laser_line_nm, c.light.laser_power_pct,
                    c.light.emission_min_nm, c.light.emission_max_nm, c.detector.gain,
                    c.detector.offset, timing, c.detector.roi.width, c.detector.roi.height,
                    to_string(c.detector.format), c.averaging.frames,
                    c.averaging.sum ? "summed" : "averaged", acquisition::frame_time_s(c, 20.0))
            .c_str());
  }
  std::fprintf(out, "%5s %4s %5s %5s %10s  %s\n", "step", "pass", "slice", "grid",
               relative ? "focus+z_um" : "z_um", "exposures");
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    const auto& s = schedule[i];
    std::string exposures;
    for (int c : s.channels) exposures += (exposures.empty() ? "" : ", ") + plan.channels[c].name;
    const bool backlash = plan.backlash.enabled && (i == 0 || s.z_um < schedule[i - 1].z_um);
    std::fprintf(out, "%5zu %4d %5d %5d %10.4f  %s%s\n", i, s.pass + 1, s.pass_slice, s.grid_index,
                 s.z_um, exposures.c_str(), backlash ? "  (approach from below)" : "");
  }
  const auto e = acquisition::estimate(plan, schedule);
  std::fprintf(out,
               "total: %d moves, %d exposures, %d planes, about %.1f s, %.1f MB of pixel data\n",
               e.moves, e.frames, e.planes, e.duration_s, e.data_bytes / 1e6);
  if (relative) std::fprintf(out, "then back to the focus\n");
  // The writer decides the same way from the same layout (storage/ome_tiff_writer.hpp).
  const acquisition::StackLayout layout = acquisition::stack_layout_of(plan, 1.0);
  const std::uint64_t file_bytes =
      acquisition::estimated_file_bytes(layout, acquisition::TiffCompression::None);
  const bool big = acquisition::plan_needs_bigtiff(plan);
  std::fprintf(
      out, "stack: %s.ome.tif, %d plane(s) of %ux%u %s, file about %.1f MB: %s\n",
      plan.name.c_str(), layout.plane_count(), layout.width, layout.height,
      std::string(to_string(layout.format)).c_str(), file_bytes / 1e6,
      big ? "BigTIFF (more than classic TIFF's 4 GiB)" : "classic TIFF (BigTIFF above 4 GiB)");
  if (plan.time) {
    // The joined stack holds every point's planes; BigTIFF as its writer decides
    // (time_series_stack.hpp).
    const double series_bytes = static_cast<double>(file_bytes) * plan.time->points;
    std::fprintf(
        out,
        "time-lapse: this stack %d times, one every %g s (%.1f s of it the stack, %.1f s waiting), "
        "%g s from the first start to the last; %s.ome.tif with T = %d, about %.1f MB: %s\n",
        plan.time->points, plan.time->interval_s, e.duration_s,
        plan.time->interval_s - e.duration_s, plan.time->duration_s(), plan.name.c_str(),
        plan.time->points, series_bytes / 1e6,
        series_bytes > static_cast<double>(acquisition::kClassicTiffLimitBytes) ? "BigTIFF"
                                                                                : "classic TIFF");
  }
}

void print_dry_run(std::FILE* out, const acquisition::PlanSeries& series) {
  if (!series.is_list) {
    print_dry_run(out, series.scans.front());
    return;
  }
  std::fprintf(out, "series %s (%s): %zu scans, run in this order\n", series.name.c_str(),
               series.source.c_str(), series.scans.size());
  double duration_s = 0;
  double bytes = 0;
  for (std::size_t i = 0; i < series.scans.size(); ++i) {
    std::fprintf(out, "\n== scan %zu of %zu\n", i + 1, series.scans.size());
    print_dry_run(out, series.scans[i]);
    const auto& plan = series.scans[i];
    const auto e = acquisition::estimate(plan, acquisition::build_schedule(plan));
    duration_s += e.duration_s;
    bytes += static_cast<double>(e.data_bytes);
  }
  std::fprintf(out, "\nseries total: %zu scans, about %.1f s, %.1f MB of pixel data\n",
               series.scans.size(), duration_s, bytes / 1e6);
}

}  // namespace pinhole::cli
