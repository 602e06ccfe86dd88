#pragma once
// The simulated instrument's clock. With realtime false, time is virtual: waits
// advance it instantly, so a 140-slice scan with stage settling and frame times
// of seconds runs as fast as the rendering allows. With realtime true it follows
// the steady clock and waits really sleep, pacing like a real instrument.

#include <chrono>
#include <mutex>

#include "pinhole/drivers/clock.hpp"

namespace pinhole::sim {

class SimClock final : public drivers::Clock {
 public:
  explicit SimClock(bool realtime);
  double now_s() const override;
  void sleep_for_s(double seconds) override;
  // Waits until now_s() >= t_s.
  void sleep_until_s(double t_s);
  bool realtime() const { return realtime_; }

 private:
  bool realtime_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mutex_;
  double virtual_s_ = 0.0;
};

}  // namespace pinhole::sim
