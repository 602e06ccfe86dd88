#pragma once
// The instrument's clock. Real rigs use the steady clock; the simulator supplies
// a virtual one so a 140-slice scan with settling waits runs in milliseconds.

#include <chrono>
#include <memory>

namespace pinhole::drivers {

class Clock {
 public:
  virtual ~Clock() = default;
  // Seconds since the clock was created.
  virtual double now_s() const = 0;
  virtual void sleep_for_s(double seconds) = 0;
};

class SteadyClock final : public Clock {
 public:
  SteadyClock();
  double now_s() const override;
  void sleep_for_s(double seconds) override;

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace pinhole::drivers
