#pragma once
// The sim driver family behind the driver interfaces: a focus stage, a
// point-scanning PMT detector and a laser/filter light path, all acting on one
// shared SimWorld.

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/detector.hpp"
#include "pinhole/drivers/light_path.hpp"
#include "pinhole/drivers/stage.hpp"
#include "pinhole/sim/detector_model.hpp"
#include "pinhole/sim/sim_world.hpp"
#include "pinhole/sim/stage_model.hpp"

namespace pinhole::sim {

class SimStage final : public drivers::Stage {
 public:
  // `section`: driver, name, travel_um, home_um, speed_um_per_s, settle_time_ms,
  // overshoot_fraction, backlash_um, position_noise_um, encoder_resolution_um.
  static std::unique_ptr<SimStage> from_config(const drivers::ConfigNode& section,
                                               std::shared_ptr<SimWorld> world);
  SimStage(std::string name, const StageParams& params, std::shared_ptr<SimWorld> world);

  std::string name() const override { return name_; }
  std::string driver() const override { return "sim"; }
  drivers::TravelLimits limits() const override { return model_->params().limits; }
  void home() override;
  void move_to(double z_um) override;
  bool is_moving() override;
  double position_um() override;
  void stop() override;

  const StageModel& model() const { return *model_; }

 private:
  void check_connected(const std::string& command) const;

  std::string name_;
  std::shared_ptr<SimWorld> world_;
  std::shared_ptr<StageModel> model_;
  long long moves_ = 0;
  bool disconnected_ = false;
};

class SimLightPath final : public drivers::LightPath {
 public:
  // `section`: driver, name, laser_lines_nm.
  static std::unique_ptr<SimLightPath> from_config(const drivers::ConfigNode& section,
                                                   std::shared_ptr<SimWorld> world);
  SimLightPath(std::string name, std::vector<double> lines_nm, std::shared_ptr<SimWorld> world);

  std::string name() const override { return name_; }
  std::string driver() const override { return "sim"; }
  std::vector<double> laser_lines_nm() const override { return lines_nm_; }
  void configure(const drivers::LightPathSettings& settings) override;
  drivers::LightPathSettings settings() const override { return world_->light(); }

 private:
  std::string name_;
  std::vector<double> lines_nm_;
  std::shared_ptr<SimWorld> world_;
  long long configures_ = 0;
  bool disconnected_ = false;
};

class SimDetector final : public drivers::Detector {
 public:
  // `section`: driver, name, preset, and DetectorModelParams overrides.
  static std::unique_ptr<SimDetector> from_config(const drivers::ConfigNode& section,
                                                  std::shared_ptr<SimWorld> world);
  SimDetector(std::string name, const DetectorModelParams& params, std::shared_ptr<SimWorld> world);

  std::string name() const override { return name_; }
  std::string driver() const override { return "sim"; }
  std::string detector_type() const override { return "PMT"; }  // a point scanner's
  void configure(const drivers::DetectorSettings& settings) override;
  drivers::DetectorSettings settings() const override { return settings_; }
  void start() override;
  void trigger() override;
  drivers::Frame grab(std::chrono::milliseconds timeout) override;
  void stop() override;

  const DetectorModel& model() const { return model_; }
  // Renders and digitises one exposure exactly as a grab would, at the given true
  // stage position (no clock, no faults); bleaches like a real exposure.
  drivers::Frame snap_at(double stage_true_z_um, const drivers::LightPathSettings& light);

 private:
  struct Exposure {
    std::uint64_t sequence;
    double start_s;
    double end_s;
    drivers::LightPathSettings light;
    long long timeouts_left;
  };
  void check_connected(const std::string& command) const;
  drivers::Frame develop(const Exposure& exposure, double stage_true_z_um);
  [[noreturn]] void time_out(std::chrono::milliseconds timeout, const std::string& reply);
  Exposure make_exposure(std::uint64_t sequence, double start_s) const;

  std::string name_;
  DetectorModel model_;
  std::shared_ptr<SimWorld> world_;
  drivers::DetectorSettings settings_;
  bool started_ = false;
  bool disconnected_ = false;
  std::uint64_t next_sequence_ = 0;
  double busy_until_s_ = 0.0;
  std::deque<Exposure> pending_;
  double free_run_origin_s_ = 0.0;
  double free_run_frame_s_ = 0.0;
  std::uint64_t free_run_base_ = 0;
};

}  // namespace pinhole::sim
