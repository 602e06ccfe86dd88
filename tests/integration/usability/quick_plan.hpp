#pragma once
// Test helper: plans of a fraction of a second on the simulator (a 128 x 128
// field around the bead, 20 slices), written with absolute paths so they run
// from any folder, and the pinhole binary run on them.
#include <filesystem>
#include <memory>
#include <string>

#include "run_command.hpp"
#include "temp_file.hpp"

namespace pinhole::test {

inline const std::string kSource = PINHOLE_SOURCE_DIR;
inline const std::string kPinhole = PINHOLE_BIN;

struct QuickPlan {
  std::string name = "quick";
  std::string hardware = kSource + "/config/hardware/sim.yaml";
  std::string top;  // extra top-level lines
  std::string stack = "{start_um: 0.0, step_um: 1.0, slices: 20, settle: {time_ms: 2}}";
  std::string channel =
      "{name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8, pixel_dwell_us: "
      "4.0,\n"
      "     measure: {iso: auto, min_object_um3: 10, blur_correction: psf}}";
  std::string more_channels;  // further "  - {...}" lines

  std::string text() const {
    return "name: " + name + "\nhardware: " + hardware + "\ndyes: " + kSource +
           "/config/dyes.yaml\n" + top + "stack: " + stack +
           "\ndetector: {format: mono8, roi: {x: 192, y: 192, width: 128, height: 128}}\n" +
           "channels:\n  - " + channel + "\n" + more_channels;
  }
  std::filesystem::path write(const TempDir& dir) const {
    return dir.write(name + ".yaml", text());
  }
};

inline std::string quote(const std::filesystem::path& p) {
  return "'" + p.string() + "'";
}

inline CommandResult pinhole(const std::string& arguments) {
  return run_command(kPinhole + " " + arguments);
}

// A quick plan scanned once for a test suite (a fixture's SetUpTestSuite
// makes one): the folder it wrote into and what `pinhole scan -q` said.
struct ScannedQuickPlan {
  explicit ScannedQuickPlan(const QuickPlan& plan)
      : name(plan.name),
        scan(pinhole("scan -q " + quote(plan.write(dir)) + " --out " + quote(dir.path()))) {}
  std::filesystem::path stack() const { return dir.path() / (name + ".ome.tif"); }
  std::filesystem::path report() const { return dir.path() / (name + ".report.json"); }

  TempDir dir;
  std::string name;
  CommandResult scan;
};

}  // namespace pinhole::test
