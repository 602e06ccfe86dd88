#pragma once
// A plan file holding a list of scans run one after another (a gain or
// threshold series, repeats): the top-level `scans:` list, each entry a scan
// with its own name, and every other top-level key a default the entries share.
//
//   hardware: ../hardware/sim.yaml
//   stack: {start_um: 0, step_um: 0.5, slices: 38}
//   channels: [{name: red, dye: Texas Red, gain: 500, ...}]
//   scans:
//     - name: bead-gain-450
//       channels: [{name: red, gain: 450}]    # merged into the shared channel 'red'
//     - name: bead-gain-550
//       stack: {step_um: 0.25, slices: 76}    # merged into the shared stack
//
// An entry's maps merge into the shared maps key by key (its own keys win);
// its channels merge by name into the shared channels, which keep their order.
// Keys that exclude each other replace the shared ones they conflict with
// (centre_um/range_um against start_um/stop_um/step_um, stop_um against slices,
// exposure_us against pixel_dwell_us, measure.prefilter drops the shared
// gaussian_sigma_um). Every value keeps the file position it was written at,
// so an error in the shared part or in any entry names file:line:col and the
// entry's key path (scans[2].channels[0].gain ...).

#include <filesystem>
#include <string>
#include <vector>

#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/drivers/config_node.hpp"

namespace pinhole::acquisition {

struct PlanSeries {
  std::string name;                 // the file's `name`, else its file name without extension
  std::filesystem::path source;
  bool is_list = false;             // false: the file is a single plan
  std::vector<ScanPlan> scans;      // in the order they run; names unique
};

// True when the document is a list of scans (has `scans:`).
bool is_plan_list(const drivers::ConfigNode& root);

// One plan or a list; every entry is fully validated before anything runs.
// Throws drivers::ConfigError (file:line:col: key message).
PlanSeries parse_plan_series(const drivers::ConfigNode& root);
PlanSeries load_plan_series(const std::filesystem::path& path);

}  // namespace pinhole::acquisition
