#pragma once
// A plan against the instrument it will run on. What would fail at the first
// move (a laser line the light path lacks, z outside the stage's travel, a gain
// or ROI the detector refuses) or give a black channel (a dye its line barely
// excites, an emission band that misses the dye or passes the laser) is refused
// before anything moves, at the place in the plan that asks for it. `pinhole
// validate`, `pinhole scan` (and its --dry-run) and pinholed's submission all
// check through here, so they say the same.

#include <string>
#include <vector>

#include "pinhole/acquisition/engine/instrument_traits.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"

namespace pinhole::acquisition {

// Excitation at the laser line, relative to the dye's peak (the simulator's
// spectra, sim/spectra.hpp): below kRefusedExcitation the channel is noise
// alone, below kWeakExcitation it is dim (a warning).
inline constexpr double kRefusedExcitation = 0.01;
inline constexpr double kWeakExcitation = 0.05;
// The fraction of the dye's emission inside the band, likewise.
inline constexpr double kRefusedEmission = 0.01;
inline constexpr double kWeakEmission = 0.05;

// Throws drivers::ConfigError at the plan's key for the first thing the
// instrument cannot do; returns the warnings, each placed the same way.
std::vector<std::string> check_plan_on_instrument(const ScanPlan& plan,
                                                  const InstrumentTraits& instrument);

}  // namespace pinhole::acquisition
