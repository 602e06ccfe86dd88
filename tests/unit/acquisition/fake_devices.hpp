#pragma once
// Minimal in-test devices: enough behaviour to check what the engine does with
// them, independent of the simulator.

#include <functional>
#include <vector>

#include "pinhole/drivers/clock.hpp"
#include "pinhole/drivers/detector.hpp"
#include "pinhole/drivers/device_error.hpp"
#include "pinhole/drivers/light_path.hpp"
#include "pinhole/drivers/stage.hpp"

namespace pinhole::test {

class ManualClock final : public drivers::Clock {
 public:
  double now_s() const override { return t_; }
  void sleep_for_s(double s) override { t_ += s > 0 ? s : 0; }

 private:
  double t_ = 0;
};

class FakeStage final : public drivers::Stage {
 public:
  std::string name() const override { return "fake-stage"; }
  std::string driver() const override { return "fake"; }
  drivers::TravelLimits limits() const override { return {-50, 50}; }
  void home() override { z_ = 0; }
  void move_to(double z) override {
    moves.push_back(z);
    z_ = z;
  }
  bool is_moving() override { return false; }
  double position_um() override { return z_ + readback_error_um; }
  void stop() override {}

  std::vector<double> moves;
  double readback_error_um = 0;

 private:
  double z_ = 0;
};

class FakeDetector final : public drivers::Detector {
 public:
  std::string name() const override { return "fake-camera"; }
  std::string driver() const override { return "fake"; }
  void configure(const drivers::DetectorSettings& s) override {
    settings_ = s;
    ++configures;
  }
  drivers::DetectorSettings settings() const override { return settings_; }
  void start() override { running = true; }
  void trigger() override {}
  drivers::Frame grab(std::chrono::milliseconds) override {
    ++grabs;
    if (fail_grab && fail_grab(grabs)) throw drivers::TimeoutError(name(), "grab", "no frame");
    drivers::Frame f;
    f.width = settings_.roi.width + (wrong_size_at == grabs ? 1 : 0);
    f.height = settings_.roi.height;
    f.format = settings_.format;
    f.pixels.assign(f.expected_bytes(), static_cast<std::uint8_t>(grabs));
    f.meta.sequence = grabs;
    return f;
  }
  void stop() override { running = false; }

  int grabs = 0;
  int configures = 0;
  int wrong_size_at = -1;
  bool running = false;
  std::function<bool(int)> fail_grab;

 private:
  drivers::DetectorSettings settings_;
};

class FakeLightPath final : public drivers::LightPath {
 public:
  std::string name() const override { return "fake-lasers"; }
  std::string driver() const override { return "fake"; }
  std::vector<double> laser_lines_nm() const override { return {488, 561}; }
  void configure(const drivers::LightPathSettings& s) override { history.push_back(s); }
  drivers::LightPathSettings settings() const override { return history.back(); }
  std::vector<drivers::LightPathSettings> history;
};

}  // namespace pinhole::test
