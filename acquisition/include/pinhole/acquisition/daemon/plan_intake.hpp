#pragma once
// Turns a submitted plan (YAML or JSON text) into a ScanPlan for the one
// instrument this daemon drives.
//
// Paths written in the plan resolve against the daemon's plan dir (default:
// the `scans` folder beside the hardware profile's folder), as if the plan
// had been saved there, so the example plans submit unchanged.
//   hardware: must resolve to the daemon's --hardware profile; the daemon owns
//             one instrument and will not pretend to run a plan meant for another.
//   dyes:     must resolve to a file inside the config root (the plan dir's
//             parent), so a request cannot make the daemon open arbitrary files.

#include <cstddef>
#include <filesystem>
#include <string>

#include "pinhole/acquisition/plan/plan_series.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"

namespace pinhole::acquisition::daemon {

struct PlanIntakePolicy {
  std::filesystem::path hardware_profile;  // the daemon's --hardware
  std::filesystem::path plan_dir;          // relative paths in plans resolve here

  // plan_dir = PROFILE_DIR/../scans.
  static PlanIntakePolicy beside_profile(const std::filesystem::path& hardware_profile);
};

// Throws drivers::ConfigError as "SOURCE:line:col: key message" for any problem.
// A plan file with a `scans:` list is refused here (it is a series).
ScanPlan parse_submitted_plan(const std::string& text, const std::string& source,
                              const PlanIntakePolicy& policy);

// How many scans the text would queue (1, or the length of its `scans:` list),
// read before any entry is validated so a series too long for the queue is
// refused at the cost of parsing it once. Throws drivers::ConfigError for text
// that is not YAML.
std::size_t submitted_scan_count(const std::string& text, const std::string& source);

// A single plan (is_list false, one scan) or a plan file with a `scans:` list,
// each entry checked as above (its own `hardware` and `dyes`, or the shared
// ones) and fully validated before anything is queued.
PlanSeries parse_submitted_series(const std::string& text, const std::string& source,
                                  const PlanIntakePolicy& policy);

}  // namespace pinhole::acquisition::daemon
