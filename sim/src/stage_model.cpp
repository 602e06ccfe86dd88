#include "pinhole/sim/stage_model.hpp"

#include <cmath>

#include "pinhole/sim/rng.hpp"

namespace pinhole::sim {

StageModel::StageModel(const StageParams& params, std::uint64_t seed)
    : params_(params), seed_(seed), target_(params.home_um), start_um_(params.home_um),
      rest_um_(params.home_um) {}

void StageModel::move(double target_um, double now_s, double extra_error_um) {
  std::lock_guard lock(mutex_);
  const double from = position_locked(now_s);
  const double step = target_um - target_;
  if (step != 0.0) {
    const int direction = step > 0 ? +1 : -1;
    last_direction_ = direction;
  }
  ++moves_;
  const std::pair<long long, int> approach{std::llround(target_um * 1e4), last_direction_};
  CounterRng rng(combine(combine(combine(seed_, static_cast<std::uint64_t>(approach.first)),
                                 static_cast<std::uint64_t>(approach.second + 2)),
                         approaches_[approach]++));
  const double noise = params_.position_noise_um > 0 ? params_.position_noise_um * rng.normal() : 0.0;
  target_ = target_um;
  stalled_ = false;
  rest_um_ = target_um + (last_direction_ < 0 ? params_.backlash_um : 0.0) + noise + extra_error_um;
  start_s_ = now_s;
  start_um_ = from;
  const double distance = std::abs(rest_um_ - from);
  ramp_end_s_ = now_s + distance / params_.speed_um_per_s;
  overshoot_um_ = params_.overshoot_fraction * (rest_um_ - from);
  // Decay time constant: settle_time covers five of them; more if the overshoot is large.
  const double tau = params_.settle_time_s / 5.0;
  double settle = params_.settle_time_s;
  if (tau > 0 && std::abs(overshoot_um_) > params_.settle_tolerance_um) {
    settle = std::max(settle, tau * std::log(std::abs(overshoot_um_) / params_.settle_tolerance_um));
  }
  settled_s_ = ramp_end_s_ + settle;
}

void StageModel::stop(double now_s) {
  std::lock_guard lock(mutex_);
  const double here = position_locked(now_s);
  stalled_ = false;
  start_s_ = ramp_end_s_ = settled_s_ = now_s;  // settled already
  start_um_ = rest_um_ = here;
  overshoot_um_ = 0.0;
  target_ = here;
}

void StageModel::stall(double now_s) {
  std::lock_guard lock(mutex_);
  const double here = position_locked(now_s);
  start_s_ = ramp_end_s_ = settled_s_ = now_s;
  start_um_ = rest_um_ = here;
  overshoot_um_ = 0.0;
  stalled_ = true;
}

double StageModel::target_um() const {
  std::lock_guard lock(mutex_);
  return target_;
}

double StageModel::true_position_um(double t) const {
  std::lock_guard lock(mutex_);
  return position_locked(t);
}

double StageModel::position_locked(double t) const {
  if (t <= start_s_) return start_um_;
  const double peak = rest_um_ + overshoot_um_;
  if (t < ramp_end_s_) {
    return start_um_ + (peak - start_um_) * (t - start_s_) / (ramp_end_s_ - start_s_);
  }
  // Once settled the stage rests exactly, so a plane's true z is reproducible.
  const double tau = params_.settle_time_s / 5.0;
  if (tau == 0.0 || t >= settled_s_) return rest_um_;
  return rest_um_ + overshoot_um_ * std::exp(-(t - ramp_end_s_) / tau);
}

double StageModel::readback_um(double t) const {
  std::lock_guard lock(mutex_);
  const double p = position_locked(t);
  const double res = params_.encoder_resolution_um;
  return res > 0 ? std::round(p / res) * res : p;
}

bool StageModel::moving(double t) const {
  std::lock_guard lock(mutex_);
  return stalled_ || t < settled_s_;
}

}  // namespace pinhole::sim
