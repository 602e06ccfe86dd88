#pragma once
// Test helper: config/hardware/sim.yaml with a `simulation.faults` list, written
// to a temporary folder (its relative paths made absolute), for fault injection.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace pinhole::test {

inline std::string sim_profile_with_faults(const std::string& faults_yaml) {
  const std::string config = std::string(PINHOLE_SOURCE_DIR) + "/config";
  std::ifstream in(config + "/hardware/sim.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    if (at == std::string::npos) throw std::logic_error("sim.yaml no longer has '" + from + "'");
    s.replace(at, from.size(), to);
  };
  replace("faults: []", "faults: " + faults_yaml);
  replace("../dyes.yaml", config + "/dyes.yaml");
  replace("../specimens/bead.yaml", config + "/specimens/bead.yaml");
  return s;
}

inline std::filesystem::path write_sim_profile_with_faults(const std::filesystem::path& dir, const std::string& faults_yaml,
                                                           const std::string& name = "sim-faults.yaml") {
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << sim_profile_with_faults(faults_yaml);
  return path;
}

}  // namespace pinhole::test
