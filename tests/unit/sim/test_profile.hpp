#pragma once
// Helpers the sim tests share: profiles written on the fly, devices built
// through the registry exactly as the acquisition layer builds them.

#include <memory>
#include <string>

#include "pinhole/drivers/registry.hpp"
#include "pinhole/sim/sim.hpp"

namespace pinhole::sim::testing {

// Absolute path of a repository file.
std::string repo_path(const std::string& relative);

// A profile text with `simulation_extra` (lines indented by two spaces) added to
// the simulation section and extra device keys. `specimen` is an absolute path,
// or a file name in config/specimens.
std::string profile_text(const std::string& simulation_extra = "",
                         const std::string& stage_extra = "",
                         const std::string& detector_extra = "",
                         const std::string& specimen = "bead.yaml", int seed = 7);

struct Rig {
  std::unique_ptr<drivers::DeviceContext> context;
  std::unique_ptr<drivers::Stage> stage;
  std::unique_ptr<drivers::Detector> detector;
  std::unique_ptr<drivers::LightPath> light_path;
  std::shared_ptr<SimWorld> world;
};
Rig make_rig(const std::string& profile_text);

// Moves, waits for settling on the instrument clock, triggers, grabs.
drivers::Frame snap(Rig& rig, double z_um);

// Writes `text` to a temporary file and returns its absolute path.
std::string write_temp(const std::string& name, const std::string& text);

// Mean of the pixels in a rectangle.
double mean_in(const drivers::Frame& frame, int x0, int y0, int x1, int y1);

}  // namespace pinhole::sim::testing
