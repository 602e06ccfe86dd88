#pragma once
// The focus stage's physics as a function of time: a move ramps at a constant
// speed to the target plus an overshoot, which then decays exponentially; the
// stage reports busy until settle_time after the ramp (longer if the overshoot is
// not yet within settle_tolerance_um) and then rests exactly. Backlash: the stage is
// calibrated for upward approach; after a downward move it rests backlash_um
// above the target, so reversing direction shows up in the read-back. Each move
// also ends off target by a seeded Gaussian position error, keyed by the target,
// the direction and how often that target was approached - not by the move count -
// so a plane's position does not depend on the order of the planes. The read-back is the
// true position quantised to the encoder resolution (a linear encoder on the stage).
// Thread-safe: the detector reads the true position while the stage is driven.

#include <cstdint>
#include <map>
#include <mutex>
#include <utility>

#include "pinhole/drivers/stage.hpp"

namespace pinhole::sim {

struct StageParams {
  drivers::TravelLimits limits{-100.0, 100.0};
  double home_um = 0.0;
  double speed_um_per_s = 1000.0;
  double settle_time_s = 0.005;
  double overshoot_fraction = 0.05;  // of the step, past the target
  double backlash_um = 0.0;
  double position_noise_um = 0.0;    // sd of where a move ends
  double encoder_resolution_um = 0.001;
  // The stage reports settled once settle_time has passed and the overshoot is below this.
  double settle_tolerance_um = 0.0005;
};

class StageModel {
 public:
  StageModel(const StageParams& params, std::uint64_t seed);

  const StageParams& params() const { return params_; }
  // Starts a move at time now_s; `extra_error_um` is added to where it ends (fault injection).
  void move(double target_um, double now_s, double extra_error_um = 0.0);
  // Freezes the stage where it is at now_s.
  void stop(double now_s);
  // A stalled stage does not move and never reports settled until the next command.
  void stall(double now_s);

  double true_position_um(double t_s) const;
  double readback_um(double t_s) const;
  bool moving(double t_s) const;
  double target_um() const;

 private:
  double position_locked(double t_s) const;

  mutable std::mutex mutex_;
  StageParams params_;
  std::uint64_t seed_;
  std::uint64_t moves_ = 0;
  double target_;
  int last_direction_ = +1;
  bool stalled_ = false;
  // Trajectory of the current move.
  double start_s_ = 0.0, start_um_, ramp_end_s_ = 0.0, rest_um_, overshoot_um_ = 0.0;
  double settled_s_ = 0.0;
  std::map<std::pair<long long, int>, std::uint64_t> approaches_;
};

}  // namespace pinhole::sim
