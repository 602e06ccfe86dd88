#pragma once
// Test helper: the real `pinhole` binary on rigs with real-driver devices. Writes
// a one-channel plan, runs `pinhole scan` as a child process, and reads back the
// report and (through tifffile, tests/integration/drivers/check_camera_stack.py)
// the stack; finds entries of `pinhole devices --json`.
// Needs PINHOLE_BIN, PINHOLE_SOURCE_DIR and DRIVERS_IT_DIR defined by the test target.

#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "temp_file.hpp"

namespace pinhole::test {

inline const std::string kSourceDir = PINHOLE_SOURCE_DIR;
inline const std::string kPinholeBin = PINHOLE_BIN;

// A one-channel (CMFDA, green) plan measured at iso 100, camera-sized frames.
struct CameraPlan {
  std::string name = "camera-scan";
  std::string hardware;  // profile path
  std::string format = "mono8";
  int slices = 8;
  double start_um = 1.0;
  double step_um = 0.5;
  std::string settle = "{time_ms: 2}";
  int width = 64, height = 48;  // under 8 KiB a frame: one TIFF strip
  int frame_timeout_ms = 3000;
  int gain = 0;

  std::string text() const {
    return "name: " + name + "\n"
           "hardware: " + hardware + "\n"
           "dyes: " + kSourceDir + "/config/dyes.yaml\n"
           "stack: {start_um: " + std::to_string(start_um) + ", step_um: " + std::to_string(step_um) +
           ", slices: " + std::to_string(slices) + ", settle: " + settle + "}\n"
           "detector: {format: " + format + ", roi: {width: " + std::to_string(width) + ", height: " +
           std::to_string(height) + "}, frame_timeout_ms: " + std::to_string(frame_timeout_ms) + "}\n"
           "channels:\n"
           "  - name: green\n"
           "    dye: CMFDA\n"
           "    laser_power_pct: 10\n"
           "    gain: " + std::to_string(gain) + "\n"
           "    exposure_us: 10000\n"
           "    measure: {iso: 100}\n";
  }
};

struct CameraScanOutput {
  CommandResult run;
  nlohmann::json report;  // null when none was written
  nlohmann::json stack;   // null when tifffile could not read the stack
};

// `env` goes before the command (VAR=value ...); `pattern` names the camera's test
// pattern for the checker (aravis, fakev4l2).
inline CameraScanOutput run_camera_scan(const TempDir& dir, const CameraPlan& plan, const std::string& env = "",
                                        const std::string& pattern = "aravis") {
  CameraScanOutput r;
  const auto plan_file = dir.write(plan.name + ".yaml", plan.text());
  const auto out = dir.path() / "out";
  r.run = run_command(env + (env.empty() ? "" : " ") + kPinholeBin + " scan " + plan_file.string() + " -q --force --out " +
                      out.string());
  const auto report = out / (plan.name + ".report.json");
  if (std::filesystem::exists(report)) r.report = nlohmann::json::parse(read_text(report));
  const auto stack = out / (plan.name + ".ome.tif");
  if (!std::filesystem::exists(stack)) return r;
  const auto check = run_command("/usr/bin/python3 " + std::string(DRIVERS_IT_DIR) + "/check_camera_stack.py " +
                                 stack.string() + " --pattern " + pattern);
  if (check.exit_code == 0) r.stack = nlohmann::json::parse(check.out);
  else std::fprintf(stderr, "checker: %s\n", check.err.c_str());
  return r;
}

// The entry of a `pinhole devices --json` list whose `key` is `value`; null when none.
inline nlohmann::json find_device(const nlohmann::json& list, const std::string& key, const std::string& value) {
  for (const auto& d : list) {
    if (d.contains(key) && d[key] == value) return d;
  }
  return nullptr;
}

}  // namespace pinhole::test
