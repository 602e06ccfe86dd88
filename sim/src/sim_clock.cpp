#include "pinhole/sim/sim_clock.hpp"

#include <thread>

namespace pinhole::sim {

SimClock::SimClock(bool realtime) : realtime_(realtime), start_(std::chrono::steady_clock::now()) {}

double SimClock::now_s() const {
  if (realtime_) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  std::lock_guard lock(mutex_);
  return virtual_s_;
}

void SimClock::sleep_for_s(double seconds) {
  if (!(seconds > 0)) return;
  if (realtime_) {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    return;
  }
  std::lock_guard lock(mutex_);
  virtual_s_ += seconds;
}

void SimClock::sleep_until_s(double t_s) { sleep_for_s(t_s - now_s()); }

}  // namespace pinhole::sim
