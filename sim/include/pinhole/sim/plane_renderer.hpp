#pragma once
// Noise-free rendering: the expected photon count of every pixel of one focal
// plane, for one channel's light path. Each compartment adds its dye's
// concentration times its blurred indicator (outer surface minus inner surface),
// weighted by how strongly the channel excites and collects that dye, with the
// dye's own PSF (lateral width from the laser line, axial from its emission).
// Pixels far from every object cost nothing beyond the background fill.

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pinhole/drivers/dye.hpp"
#include "pinhole/drivers/frame.hpp"
#include "pinhole/drivers/light_path.hpp"
#include "pinhole/sim/ellipsoid_blur.hpp"
#include "pinhole/sim/optics.hpp"
#include "pinhole/sim/specimen.hpp"

namespace pinhole::sim {

struct Optics {
  Objective objective;
  double pinhole_au = 1.0;
  double pixel_um = 0.1946;
};

// How strongly a channel sees a dye, relative to a brightness-1 dye at full
// power, peak excitation and its whole emission band.
double channel_efficiency(const drivers::Dye& dye, const drivers::LightPathSettings& light);
// Relative excitation dose of one frame (bleaching): power fraction * excitation * dwell.
double excitation_dose(const drivers::Dye& dye, const drivers::LightPathSettings& light,
                       double dwell_us);

class PlaneRenderer {
 public:
  PlaneRenderer(const Specimen& specimen, const drivers::DyeLibrary& dyes, const Optics& optics);

  // The PSF this renderer uses for `dye` under `laser_line_nm`.
  PsfWidths psf(const std::string& dye, double laser_line_nm) const;

  // Expected photons for the ROI at true focal depth `true_z_um`. `remaining` gives
  // each dye's unbleached fraction (absent = 1).
  std::vector<float> render(double true_z_um, const drivers::LightPathSettings& light,
                            const drivers::Roi& roi, double dwell_us, double photons_per_us,
                            const std::map<std::string, double>& remaining) const;

 private:
  struct Term {
    int surface;  // index into surfaces_
    std::string dye;
    double coefficient;  // concentration, negative for an inner boundary
  };
  using Blurs = std::vector<BlurredEllipsoid>;
  std::shared_ptr<const Blurs> blurs_for(const std::string& dye, double laser_line_nm) const;

  const Specimen& specimen_;
  const drivers::DyeLibrary& dyes_;
  Optics optics_;
  std::vector<const Surface*> surfaces_;
  std::vector<Term> terms_;
  mutable std::mutex cache_mutex_;
  mutable std::map<std::pair<std::string, double>, std::shared_ptr<const Blurs>> cache_;
};

}  // namespace pinhole::sim
