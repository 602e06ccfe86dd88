#pragma once
// Decorators that time every call into an instrument's devices (wall clock),
// for the engine-overhead benchmark: a scan's wall time minus the time spent
// inside the devices is what pinhole itself costs. On the simulator "inside the
// devices" is mostly plane rendering, which a real instrument does in hardware.

#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <memory>

#include "pinhole/drivers/detector.hpp"
#include "pinhole/drivers/light_path.hpp"
#include "pinhole/drivers/stage.hpp"

namespace pinhole::bench {

using BenchClock = std::chrono::steady_clock;

// Accumulates the wall time of the calls it scopes.
struct DeviceTime {
  std::atomic<std::int64_t> ns{0};
  std::atomic<std::int64_t> last_grab_ns{0};  // steady_clock time the last grab() returned
  double seconds() const { return double(ns.load()) * 1e-9; }
};

class Timed {
 public:
  explicit Timed(DeviceTime& t) : t_(t), start_(BenchClock::now()) {}
  ~Timed() { t_.ns += (BenchClock::now() - start_).count(); }

 private:
  DeviceTime& t_;
  BenchClock::time_point start_;
};

class TimedStage final : public drivers::Stage {
 public:
  TimedStage(std::unique_ptr<drivers::Stage> inner, DeviceTime& t)
      : inner_(std::move(inner)), t_(t) {}
  std::string name() const override { return inner_->name(); }
  std::string driver() const override { return inner_->driver(); }
  drivers::TravelLimits limits() const override { return inner_->limits(); }
  void home() override {
    Timed _(t_);
    inner_->home();
  }
  void move_to(double z_um) override {
    Timed _(t_);
    inner_->move_to(z_um);
  }
  bool is_moving() override {
    Timed _(t_);
    return inner_->is_moving();
  }
  double position_um() override {
    Timed _(t_);
    return inner_->position_um();
  }
  void stop() override {
    Timed _(t_);
    inner_->stop();
  }

 private:
  std::unique_ptr<drivers::Stage> inner_;
  DeviceTime& t_;
};

class TimedDetector final : public drivers::Detector {
 public:
  TimedDetector(std::unique_ptr<drivers::Detector> inner, DeviceTime& t)
      : inner_(std::move(inner)), t_(t) {}
  std::string name() const override { return inner_->name(); }
  std::string driver() const override { return inner_->driver(); }
  void configure(const drivers::DetectorSettings& s) override {
    Timed _(t_);
    inner_->configure(s);
  }
  drivers::DetectorSettings settings() const override { return inner_->settings(); }
  void start() override {
    Timed _(t_);
    inner_->start();
  }
  void trigger() override {
    Timed _(t_);
    inner_->trigger();
  }
  drivers::Frame grab(std::chrono::milliseconds timeout) override {
    drivers::Frame f;
    {
      Timed _(t_);
      f = inner_->grab(timeout);
    }
    t_.last_grab_ns = BenchClock::now().time_since_epoch().count();
    return f;
  }
  void stop() override {
    Timed _(t_);
    inner_->stop();
  }

 private:
  std::unique_ptr<drivers::Detector> inner_;
  DeviceTime& t_;
};

class TimedLightPath final : public drivers::LightPath {
 public:
  TimedLightPath(std::unique_ptr<drivers::LightPath> inner, DeviceTime& t)
      : inner_(std::move(inner)), t_(t) {}
  std::string name() const override { return inner_->name(); }
  std::string driver() const override { return inner_->driver(); }
  std::vector<double> laser_lines_nm() const override { return inner_->laser_lines_nm(); }
  void configure(const drivers::LightPathSettings& s) override {
    Timed _(t_);
    inner_->configure(s);
  }
  drivers::LightPathSettings settings() const override { return inner_->settings(); }

 private:
  std::unique_ptr<drivers::LightPath> inner_;
  DeviceTime& t_;
};

// The engine's overhead as every engine benchmark reports it: the wall time
// outside the device calls, against the instrument time the devices took.
inline void report_engine_overhead(benchmark::State& state, double device_s, double wall_s,
                                   double in_devices_s) {
  state.counters["device_s"] = device_s;
  state.counters["wall_s"] = wall_s;
  state.counters["in_devices_s"] = in_devices_s;
  state.counters["overhead_s"] = wall_s - in_devices_s;
  state.counters["overhead_pct"] = 100.0 * (wall_s - in_devices_s) / device_s;
}

}  // namespace pinhole::bench
