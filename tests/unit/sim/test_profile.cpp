#include "test_profile.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <unistd.h>

namespace pinhole::sim::testing {

std::string repo_path(const std::string& relative) {
  return (std::filesystem::path(PINHOLE_SOURCE_DIR) / relative).string();
}

std::string profile_text(const std::string& simulation_extra, const std::string& stage_extra,
                         const std::string& detector_extra, const std::string& specimen, int seed) {
  const std::string specimen_path =
      specimen.starts_with("/") ? specimen : repo_path("config/specimens/" + specimen);
  return fmt::format(R"(name: test
description: sim test rig
simulation:
  seed: {}
  dyes: "{}"
  specimen: "{}"
  objective: {{na: 1.4, immersion_index: 1.518}}
{}
stage:
  driver: sim
  name: focus
{}
detector:
  driver: sim
  name: pmt
{}
light_path:
  driver: sim
  name: lasers
)",
                     seed, repo_path("config/dyes.yaml"), specimen_path, simulation_extra, stage_extra,
                     detector_extra);
}

Rig make_rig(const std::string& text) {
  Rig rig;
  rig.context = std::make_unique<drivers::DeviceContext>(drivers::ConfigNode::parse(text, "test-profile.yaml"));
  drivers::Registry registry;
  register_drivers(registry);
  const auto& p = rig.context->profile();
  rig.stage = registry.make_stage(p.child("stage"), *rig.context);
  rig.detector = registry.make_detector(p.child("detector"), *rig.context);
  rig.light_path = registry.make_light_path(p.child("light_path"), *rig.context);
  rig.world = find_world(*rig.context);
  return rig;
}

drivers::Frame snap(Rig& rig, double z_um) {
  rig.stage->move_to(z_um);
  auto clock = rig.context->clock();
  while (rig.stage->is_moving()) clock->sleep_for_s(0.001);
  rig.detector->start();
  rig.detector->trigger();
  drivers::Frame frame = rig.detector->grab(std::chrono::milliseconds(5000));
  rig.detector->stop();
  return frame;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / fmt::format("pinhole-sim-test-{}", getpid());
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

double mean_in(const drivers::Frame& frame, int x0, int y0, int x1, int y1) {
  double sum = 0;
  int n = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      sum += frame.value(x, y);
      ++n;
    }
  return sum / n;
}

}  // namespace pinhole::sim::testing
