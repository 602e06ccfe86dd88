#pragma once
// Test helper for reliability tests of the pinhole binary: a quick bead plan on
// a given hardware profile, a child `pinhole scan` that can be killed at any
// point, and the planes of a stack.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pinhole/acquisition/storage/stack_reader.hpp"

namespace pinhole::test {

inline const std::string kConfigDir = std::string(PINHOLE_SOURCE_DIR) + "/config";

// config/scans/bead-quick.yaml on `hardware` (absolute), unmeasured so it is quick.
inline std::filesystem::path write_quick_plan(const std::filesystem::path& dir, const std::string& name,
                                              const std::string& hardware = kConfigDir + "/hardware/sim.yaml",
                                              int slices = 38) {
  std::filesystem::create_directories(dir);
  const auto path = dir / (name + ".yaml");
  std::ofstream(path) << "name: " << name << "\nhardware: " << hardware << "\ndyes: " << kConfigDir << "/dyes.yaml\n"
                      // 0.5 um steps, closer for a long stack so that it stays inside the stage's 100 um
                      << "stack: {start_um: 0.0, step_um: " << std::min(0.5, 90.0 / slices) << ", slices: " << slices
                      << ", settle: {time_ms: 2}}\n"
                      << "detector: {format: mono8, roi: {x: 192, y: 192, width: 128, height: 128}}\n"
                      << "channels:\n  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8,"
                      << " pixel_dwell_us: 4.0}\n";
  return path;
}

inline pid_t spawn_quiet(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::freopen("/dev/null", "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// Main-image planes of channel 0, in z order.
inline std::vector<std::vector<std::uint8_t>> stack_planes(const std::filesystem::path& stack) {
  acquisition::StackReader reader(stack);
  std::vector<std::vector<std::uint8_t>> out;
  for (int z = 0; z < reader.info().size_z; ++z) out.push_back(reader.read_plane(0, z).pixels);
  return out;
}

}  // namespace pinhole::test
