#pragma once
// The order in which a plan visits z positions and channels: what the engine
// executes and what `pinhole scan --dry-run` prints.

#include <cstdint>
#include <ostream>
#include <vector>

#include "pinhole/acquisition/plan/scan_plan.hpp"

namespace pinhole::acquisition {

// One stop of the stage and the exposures taken there.
struct ScheduleStep {
  int pass = 0;
  int pass_slice = 0;   // index within the pass
  int grid_index = 0;
  double z_um = 0.0;
  std::vector<int> channels;  // channel indices exposed here, in order
};

// Frame-sequential: every channel at each z. Stack-sequential: a whole pass per
// channel, so the light path changes only between passes.
// z positions are the plan's grid as written (offsets for a grid relative to the focus).
std::vector<ScheduleStep> build_schedule(const ScanPlan& plan);
// The same on `grid`: the plan's grid anchored at the focus the scan started from.
std::vector<ScheduleStep> build_schedule(const ScanPlan& plan, const ZGrid& grid);

struct ScheduleEstimate {
  int moves = 0;
  int frames = 0;               // exposures, averaging included
  int planes = 0;               // planes written to the stack
  double duration_s = 0.0;      // moves + settling + exposures
  std::uint64_t data_bytes = 0; // pixel data of the stack
};
// Rough duration from the plan alone: `move_s` per move and the frame times the
// plan implies (pixels x dwell + a flyback per line, or the exposure).
ScheduleEstimate estimate(const ScanPlan& plan, const std::vector<ScheduleStep>& schedule,
                          double move_s = 0.01, double line_flyback_us = 20.0);

double frame_time_s(const ChannelPlan& channel, double line_flyback_us);

}  // namespace pinhole::acquisition
