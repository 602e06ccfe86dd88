#include "pinhole/acquisition/plan/schedule.hpp"

namespace pinhole::acquisition {

std::vector<ScheduleStep> build_schedule(const ScanPlan& plan) { return build_schedule(plan, plan.grid); }

std::vector<ScheduleStep> build_schedule(const ScanPlan& plan, const ZGrid& grid) {
  std::vector<ScheduleStep> steps;
  const int channel_count = static_cast<int>(plan.channels.size());
  auto add_pass = [&](int pass, const std::vector<int>& channels) {
    const std::vector<int> indices = plan.passes.grid_indices(pass, grid.slices);
    for (int s = 0; s < static_cast<int>(indices.size()); ++s) {
      steps.push_back({pass, s, indices[s], grid.z_um(indices[s]), channels});
    }
  };
  if (plan.order == ChannelOrder::FrameSequential) {
    std::vector<int> all(channel_count);
    for (int c = 0; c < channel_count; ++c) all[c] = c;
    for (int pass = 0; pass < plan.passes.count; ++pass) add_pass(pass, all);
  } else {
    for (int c = 0; c < channel_count; ++c) {
      for (int pass = 0; pass < plan.passes.count; ++pass) add_pass(pass, {c});
    }
  }
  return steps;
}

double frame_time_s(const ChannelPlan& channel, double line_flyback_us) {
  const auto& d = channel.detector;
  const double one = d.pixel_dwell_us > 0
                         ? (double(d.roi.width) * d.pixel_dwell_us + line_flyback_us) * d.roi.height * 1e-6
                         : d.exposure_us * 1e-6;
  return one * channel.averaging.frames;
}

ScheduleEstimate estimate(const ScanPlan& plan, const std::vector<ScheduleStep>& schedule,
                          double move_s, double line_flyback_us) {
  ScheduleEstimate e;
  for (const ScheduleStep& step : schedule) {
    ++e.moves;
    e.duration_s += move_s + plan.settle.time_ms / 1000.0;
    for (int c : step.channels) {
      const ChannelPlan& ch = plan.channels[c];
      e.frames += ch.averaging.frames;
      ++e.planes;
      e.duration_s += frame_time_s(ch, line_flyback_us);
      e.data_bytes += std::uint64_t{ch.detector.roi.width} * ch.detector.roi.height *
                      drivers::bytes_per_pixel(ch.detector.format);
    }
  }
  return e;
}

}  // namespace pinhole::acquisition
