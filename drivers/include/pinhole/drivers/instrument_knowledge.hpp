#pragma once
// What an instrument's drivers know beyond their frames: the PSF its
// detector images a dye with, the ground truth of a specimen it renders, and
// whether reopening it gives the specimen back unbleached. A driver that
// knows declares it on the DeviceContext when it builds its device
// (DeviceContext::declare_knowledge); acquisition asks the context, never
// which driver it runs on. A real rig declares nothing and knows nothing.

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace pinhole::drivers {

// The true volume, area and centroid of one compartment of an imaged object,
// or (dye "") of the whole object.
struct GroundTruth {
  std::string object;       // e.g. "bead-1"
  std::string compartment;  // e.g. "whole", "layer-2", "cell", "capsule", "chondron"
  std::string dye;          // dye name, or "" for a union of compartments
  double volume_um3 = 0.0;
  double area_um2 = 0.0;
  std::array<double, 3> centroid_um{};  // true coordinates, image frame
};

class InstrumentKnowledge {
 public:
  virtual ~InstrumentKnowledge() = default;

  // The Gaussian PSF's standard deviations (x, y, z) in µm of stage
  // coordinates the detector images a dye excited at `excitation_nm` and
  // emitting at `emission_nm` with; empty when the instrument cannot tell.
  virtual std::optional<std::array<double, 3>> psf_sigma_um(double /*excitation_nm*/,
                                                            double /*emission_nm*/) const {
    return std::nullopt;
  }

  // The ground truth of what the instrument images; empty when it has none.
  virtual std::vector<GroundTruth> ground_truth() const { return {}; }
  // The same at time t of the instrument's clock, for a specimen that changes
  // (a simulated osmotic challenge); the above for one that does not.
  virtual std::vector<GroundTruth> ground_truth_at(double /*t_s*/) const { return ground_truth(); }

  // Whether opening the instrument again gives back its specimen as it was
  // before any exposure (a rendered one: no bleaching carried over), so that
  // repeated scans from a fresh instrument agree.
  virtual bool reopening_restores_the_specimen() const { return false; }
};

}  // namespace pinhole::drivers
