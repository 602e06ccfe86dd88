#pragma once
// The simulated data sets pinhole reproduce measures: each is written out as
// the inputs a user can rerun (specimen, hardware profile and scan plan
// under DIR/inputs/), scanned on the simulated confocal through the same
// scan runner as `pinhole simulate`, and kept as an OME-TIFF in DIR/stacks/
// with its ground truth and the simulator's PSF.

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pinhole/drivers/frame.hpp"

namespace pinhole::reproduce {

struct Paths {
  std::filesystem::path out;     // DIR
  std::filesystem::path config;  // the shipped config/ (dyes, the simulated confocal's profile)
};

// What one scan takes: the specimen, the voxel, the stack and the detector.
struct DataSetSpec {
  std::string name;  // file stem, e.g. "bright-70"
  std::string description;
  std::filesystem::path
      specimen;  // a specimen file (config/specimens/*.yaml, or written by the caller)
  double pixel_um = 0.1946;
  double start_um = 0.0;
  double step_um = 0.2622;
  int slices = 70;
  int passes = 1;
  drivers::Roi roi{};
  std::array<std::uint32_t, 2> field_px{512, 512};
  // CMFDA at 488 nm: the detector's PMT voltage, the laser power and the dwell.
  double gain_v = 700;
  double laser_power_pct = 10;
  double pixel_dwell_us = 2;
  // Measured while it is scanned, with pinhole's default pipeline: the
  // volume after every frame (LivePoint).
  bool live = false;
};

// A truth record of a whole object (the union of its compartments), its
// centroid in the stack's frame (from the ROI's corner).
struct Truth {
  std::string object;
  double volume_um3 = 0;
  double area_um2 = 0;
  std::array<double, 3> centroid_um{};
};

// The largest object's enclosed volume after a frame of a live scan.
struct LivePoint {
  int frames = 0;  // frames acquired so far
  int pass = 0;    // the pass of the last of them
  double volume_um3 = 0;
  bool coarse_ready = false;  // pass 1's coarse-grid result is out
};

struct DataSet {
  DataSetSpec spec;
  std::filesystem::path stack;
  std::filesystem::path plan;
  std::vector<Truth> truth;
  std::array<double, 3> psf_sigma_um{};  // the simulator's PSF for the channel
  std::vector<LivePoint> live;
  std::optional<double> coarse_volume_um3;  // multi-pass live scans: pass 1 alone
  std::optional<double> live_final_volume_um3;
  std::string simulate_command;  // the one command that writes the same stack
  double voxel_z_um() const { return spec.step_um; }
};

// The share (%) of the stack's voxels at or above `level` that sit at the
// format's maximum (255 in 8 bits): how much of an object's interior clipped.
double clipped_share_pct(const DataSet& data, double level);

// Writes the spec's inputs, scans them, returns the data set. on_frame:
// "frame 12 of 70" as the scan goes. Throws what the scan runner throws
// (drivers::ConfigError for inputs it refuses, std::runtime_error when the
// scan fails).
DataSet simulate_data_set(const DataSetSpec& spec, const Paths& paths,
                          const std::function<void(const std::string&)>& on_frame);

}  // namespace pinhole::reproduce
