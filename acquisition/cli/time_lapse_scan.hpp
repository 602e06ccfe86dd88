#pragma once
// `pinhole scan` of a plan with `time:`: every point's line as it is
// measured, then the series' files and one row per track.

#include "pinhole/acquisition/engine/scan_runner.hpp"

namespace pinhole::cli {

// Exit code: kExitOk when every point completed, kExitFailed otherwise.
int run_time_lapse_scan(const acquisition::ScanPlan& plan, acquisition::Instrument& instrument,
                        const acquisition::ScanOptions& options, acquisition::ScanControl& control,
                        bool quiet, bool keep_point_stacks = false);

}  // namespace pinhole::cli
