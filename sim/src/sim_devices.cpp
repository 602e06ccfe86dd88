#include "pinhole/sim/sim_devices.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "pinhole/drivers/device_error.hpp"
#include "pinhole/sim/rng.hpp"

namespace pinhole::sim {

using drivers::ConfigNode;
using drivers::DeviceError;
using drivers::TimeoutError;

// ---------------------------------------------------------------- stage

std::unique_ptr<SimStage> SimStage::from_config(const ConfigNode& section,
                                                std::shared_ptr<SimWorld> world) {
  section.allow_only({"driver", "name", "travel_um", "home_um", "speed_um_per_s", "settle_time_ms",
                      "overshoot_fraction", "backlash_um", "position_noise_um",
                      "encoder_resolution_um", "settle_tolerance_um"});
  StageParams p;
  if (auto travel = section.optional_child("travel_um")) {
    const auto v = travel->as_numbers();
    if (v.size() != 2 || !(v[0] < v[1])) travel->fail("must be [min, max] with min < max");
    p.limits = {v[0], v[1]};
  }
  p.home_um = section.number_or("home_um", std::clamp(0.0, p.limits.min_um, p.limits.max_um));
  if (!p.limits.contains(p.home_um)) {
    section.child("home_um").fail(fmt::format("must lie inside travel_um [{}, {}] (got {})",
                                              p.limits.min_um, p.limits.max_um, p.home_um));
  }
  auto set = [&](const char* key, double& value, double min, double max, double scale = 1.0) {
    if (section.has(key)) value = section.number_in(key, min, max) * scale;
  };
  set("speed_um_per_s", p.speed_um_per_s, 0.01, 1e7);
  set("settle_time_ms", p.settle_time_s, 0.0, 1e5, 1e-3);
  set("overshoot_fraction", p.overshoot_fraction, 0.0, 1.0);
  set("backlash_um", p.backlash_um, 0.0, 100.0);
  set("position_noise_um", p.position_noise_um, 0.0, 100.0);
  set("encoder_resolution_um", p.encoder_resolution_um, 0.0, 100.0);
  set("settle_tolerance_um", p.settle_tolerance_um, 1e-6, 100.0);
  return std::make_unique<SimStage>(section.string_or("name", "focus"), p, std::move(world));
}

SimStage::SimStage(std::string name, const StageParams& params, std::shared_ptr<SimWorld> world)
    : name_(std::move(name)),
      world_(std::move(world)),
      model_(std::make_shared<StageModel>(
          params, combine(world_->params().seed, hash_text("stage:" + name_)))) {
  world_->attach_stage(model_);
}

void SimStage::check_connected(const std::string& command) const {
  if (disconnected_)
    throw DeviceError(name_, command, "device not connected (simulated disconnect)");
}

void SimStage::home() {
  check_connected("home");
  model_->move(model_->params().home_um, world_->clock()->now_s());
}

void SimStage::move_to(double z_um) {
  const std::string command = fmt::format("move_to {}", z_um);
  if (!disconnected_ && world_->faults().disconnected("stage", moves_)) disconnected_ = true;
  check_connected(command);
  const auto limits = model_->params().limits;
  if (!std::isfinite(z_um) || !limits.contains(z_um)) {
    throw DeviceError(
        name_, command,
        fmt::format("target outside travel [{}, {}] µm", limits.min_um, limits.max_um));
  }
  const long long index = moves_++;
  const FaultPlan& faults = world_->faults();
  const double now = world_->clock()->now_s();
  if (faults.at(FaultKind::StageTimeout, index)) {
    throw TimeoutError(name_, command, "controller did not acknowledge (simulated timeout)");
  }
  if (faults.at(FaultKind::StageStall, index)) {
    model_->stall(now);
    return;
  }
  const Fault* error = faults.at(FaultKind::PositionError, index);
  model_->move(z_um, now, error ? error->error_um : 0.0);
}

bool SimStage::is_moving() {
  check_connected("is_moving");
  return model_->moving(world_->clock()->now_s());
}

double SimStage::position_um() {
  check_connected("position");
  return model_->readback_um(world_->clock()->now_s());
}

void SimStage::stop() {
  check_connected("stop");
  model_->stop(world_->clock()->now_s());
}

// ---------------------------------------------------------------- light path

std::unique_ptr<SimLightPath> SimLightPath::from_config(const ConfigNode& section,
                                                        std::shared_ptr<SimWorld> world) {
  section.allow_only({"driver", "name", "laser_lines_nm"});
  std::vector<double> lines{405, 488, 561, 640};
  if (auto node = section.optional_child("laser_lines_nm")) {
    lines.clear();
    for (const ConfigNode& e : node->elements()) {
      const double line = e.as_number();
      if (line < 200 || line > 1500)
        e.fail(fmt::format("must be between 200 and 1500 nm (got {})", line));
      lines.push_back(line);
    }
    if (lines.empty()) node->fail("must list at least one laser line");
  }
  return std::make_unique<SimLightPath>(section.string_or("name", "lasers"), lines,
                                        std::move(world));
}

SimLightPath::SimLightPath(std::string name, std::vector<double> lines_nm,
                           std::shared_ptr<SimWorld> world)
    : name_(std::move(name)), lines_nm_(std::move(lines_nm)), world_(std::move(world)) {}

void SimLightPath::configure(const drivers::LightPathSettings& s) {
  const std::string command =
      fmt::format("configure line {} nm, power {} %, band {}-{} nm", s.laser_line_nm,
                  s.laser_power_pct, s.emission_min_nm, s.emission_max_nm);
  if (!disconnected_ && world_->faults().disconnected("light_path", configures_))
    disconnected_ = true;
  if (disconnected_)
    throw DeviceError(name_, command, "device not connected (simulated disconnect)");
  ++configures_;
  const bool known = std::any_of(lines_nm_.begin(), lines_nm_.end(),
                                 [&](double l) { return std::abs(l - s.laser_line_nm) < 0.5; });
  if (!known) {
    throw DeviceError(
        name_, command,
        fmt::format("no {} nm laser (lines: {})", s.laser_line_nm, fmt::join(lines_nm_, ", ")));
  }
  if (!(s.laser_power_pct >= 0 && s.laser_power_pct <= 100)) {
    throw DeviceError(name_, command, "power must be 0..100 %");
  }
  if (!(s.emission_min_nm >= 300 && s.emission_max_nm <= 1200 &&
        s.emission_min_nm < s.emission_max_nm)) {
    throw DeviceError(name_, command, "emission band must be min < max within 300..1200 nm");
  }
  world_->set_light(s);
}

// ---------------------------------------------------------------- detector

std::unique_ptr<SimDetector> SimDetector::from_config(const ConfigNode& section,
                                                      std::shared_ptr<SimWorld> world) {
  section.allow_only({"driver", "name", "preset", "photons_per_us", "adu_per_photon",
                      "reference_voltage", "voltage_exponent", "default_voltage", "min_voltage",
                      "max_voltage", "excess_noise_factor", "dark_counts_per_s", "read_noise_adu",
                      "default_pixel_dwell_us", "line_flyback_us"});
  return std::make_unique<SimDetector>(section.string_or("name", "pmt"),
                                       DetectorModelParams::from_config(section), std::move(world));
}

SimDetector::SimDetector(std::string name, const DetectorModelParams& params,
                         std::shared_ptr<SimWorld> world)
    : name_(std::move(name)), model_(params), world_(std::move(world)) {
  settings_.roi = {0, 0, world_->params().field_width_px, world_->params().field_height_px};
}

void SimDetector::check_connected(const std::string& command) const {
  if (disconnected_)
    throw DeviceError(name_, command, "device not connected (simulated disconnect)");
}

void SimDetector::configure(const drivers::DetectorSettings& s) {
  check_connected("configure");
  if (started_) throw DeviceError(name_, "configure", "acquisition is running; stop first");
  const auto& p = world_->params();
  const auto& r = s.roi;
  if (r.width < 1 || r.height < 1 || std::uint64_t{r.x} + r.width > p.field_width_px ||
      std::uint64_t{r.y} + r.height > p.field_height_px) {
    throw DeviceError(
        name_, fmt::format("configure roi {}x{}+{}+{}", r.width, r.height, r.x, r.y),
        fmt::format("ROI outside the {} x {} field", p.field_width_px, p.field_height_px));
  }
  if (!(s.pixel_dwell_us == 0.0 || (s.pixel_dwell_us >= 0.1 && s.pixel_dwell_us <= 1000.0))) {
    throw DeviceError(name_, fmt::format("configure pixel_dwell_us {}", s.pixel_dwell_us),
                      "pixel dwell must be 0 (default) or 0.1..1000 µs");
  }
  const auto& mp = model_.params();
  if (!(s.gain == 0.0 || (s.gain >= mp.min_voltage && s.gain <= mp.max_voltage))) {
    throw DeviceError(name_, fmt::format("configure gain {}", s.gain),
                      fmt::format("PMT voltage must be 0 (default {} V) or {}..{} V",
                                  mp.default_voltage, mp.min_voltage, mp.max_voltage));
  }
  if (!(std::abs(s.offset) <= 65535.0) || !(s.exposure_us >= 0.0)) {
    throw DeviceError(name_,
                      fmt::format("configure offset {} exposure_us {}", s.offset, s.exposure_us),
                      "offset must be within +-65535 ADU and exposure_us >= 0");
  }
  settings_ = s;
}

void SimDetector::start() {
  check_connected("start");
  if (started_) return;
  started_ = true;
  pending_.clear();
  const double now = world_->clock()->now_s();
  busy_until_s_ = now;
  free_run_origin_s_ = now;
  free_run_base_ = next_sequence_;
  free_run_frame_s_ = model_.frame_time_s(settings_) *
                      world_->faults().slow_factor(static_cast<long long>(next_sequence_));
}

SimDetector::Exposure SimDetector::make_exposure(std::uint64_t sequence, double start_s) const {
  const double duration = model_.frame_time_s(settings_) *
                          world_->faults().slow_factor(static_cast<long long>(sequence));
  const Fault* late =
      world_->faults().at(FaultKind::FrameTimeout, static_cast<long long>(sequence));
  return {sequence, start_s, start_s + duration, world_->light(), late ? late->count : 0};
}

void SimDetector::trigger() {
  if (!disconnected_ &&
      world_->faults().disconnected("detector", static_cast<long long>(next_sequence_))) {
    disconnected_ = true;
  }
  check_connected("trigger");
  if (!started_) throw DeviceError(name_, "trigger", "not started");
  if (settings_.trigger == drivers::TriggerMode::FreeRun) return;
  const double start = std::max(world_->clock()->now_s(), busy_until_s_);
  pending_.push_back(make_exposure(next_sequence_++, start));
  busy_until_s_ = pending_.back().end_s;
}

void SimDetector::time_out(std::chrono::milliseconds timeout, const std::string& reply) {
  world_->clock()->sleep_for_s(1e-3 * static_cast<double>(timeout.count()));
  throw TimeoutError(name_, fmt::format("grab (timeout {} ms)", timeout.count()), reply);
}

drivers::Frame SimDetector::grab(std::chrono::milliseconds timeout) {
  check_connected("grab");
  if (!started_) throw DeviceError(name_, "grab", "not started");
  const FaultPlan& faults = world_->faults();
  const double timeout_s = 1e-3 * static_cast<double>(timeout.count());
  if (settings_.trigger == drivers::TriggerMode::Software) {
    if (pending_.empty()) time_out(timeout, "no frame: nothing was triggered");
    Exposure& front = pending_.front();
    if (faults.disconnected("detector", static_cast<long long>(front.sequence))) {
      disconnected_ = true;
      check_connected("grab");
    }
    if (faults.at(FaultKind::DroppedFrame, static_cast<long long>(front.sequence))) {
      const Exposure lost = front;
      pending_.pop_front();
      world_->expose(lost.light, model_.dwell_us(settings_));  // the laser still scanned
      time_out(timeout, fmt::format("frame {} lost (simulated drop)", lost.sequence));
    }
    if (front.timeouts_left > 0) {
      --front.timeouts_left;
      time_out(timeout, fmt::format("frame {} late (simulated timeout)", front.sequence));
    }
    if (front.end_s > world_->clock()->now_s() + timeout_s) {
      time_out(timeout, fmt::format("frame {} not complete", front.sequence));
    }
    const Exposure exposure = front;
    pending_.pop_front();
    world_->clock()->sleep_until_s(exposure.end_s);
    return develop(exposure, world_->stage_true_position_um(exposure.start_s));
  }
  // Free run: frames follow each other from start(); the frame buffer holds one
  // frame, so frames nobody grabbed in time are lost (their dose still counts).
  const double period = free_run_frame_s_;
  for (;;) {
    const double now = world_->clock()->now_s();
    const auto latest_done =
        static_cast<long long>(std::floor((now - free_run_origin_s_) / period)) - 1;
    long long k = static_cast<long long>(next_sequence_ - free_run_base_);
    for (; k < latest_done; ++k) world_->expose(world_->light(), model_.dwell_us(settings_));
    next_sequence_ = free_run_base_ + static_cast<std::uint64_t>(k);
    if (faults.disconnected("detector", static_cast<long long>(next_sequence_))) {
      disconnected_ = true;
      check_connected("grab");
    }
    const double start = free_run_origin_s_ + static_cast<double>(k) * period;
    Exposure exposure{next_sequence_, start, start + period, world_->light(), 0};
    if (exposure.end_s > now + timeout_s)
      time_out(timeout, fmt::format("frame {} not complete", exposure.sequence));
    world_->clock()->sleep_until_s(exposure.end_s);
    ++next_sequence_;
    if (faults.at(FaultKind::DroppedFrame, static_cast<long long>(exposure.sequence))) {
      world_->expose(exposure.light, model_.dwell_us(settings_));
      continue;  // the sequence number shows the gap
    }
    return develop(exposure, world_->stage_true_position_um(exposure.start_s));
  }
}

void SimDetector::stop() {
  check_connected("stop");
  started_ = false;
  pending_.clear();
}

drivers::Frame SimDetector::snap_at(double stage_true_z_um,
                                    const drivers::LightPathSettings& light) {
  const double now = world_->clock()->now_s();
  Exposure exposure{next_sequence_++, now, now + model_.frame_time_s(settings_), light, 0};
  return develop(exposure, stage_true_z_um);
}

drivers::Frame SimDetector::develop(const Exposure& exposure, double stage_true_z_um) {
  const auto& s = settings_;
  const double z_true = world_->focus_true_z_um(stage_true_z_um);
  const double dwell = model_.dwell_us(s);
  const std::vector<float> expected =
      world_->renderer_at(exposure.start_s)
          ->render(z_true, exposure.light, s.roi, dwell, model_.params().photons_per_us,
                   world_->remaining());
  world_->expose(exposure.light, dwell);

  // The noise of an exposure is keyed by what identifies it, not by when it was taken.
  std::uint64_t key = combine(world_->params().seed, hash_text("detector:" + name_));
  key = combine(key, static_cast<std::uint64_t>(std::llround(z_true * 1e4)));  // 0.1 nm
  for (double v :
       {exposure.light.laser_line_nm, exposure.light.laser_power_pct,
        exposure.light.emission_min_nm, exposure.light.emission_max_nm, s.gain, s.offset, dwell}) {
    key = combine(key, static_cast<std::uint64_t>(std::llround(v * 1e3)));
  }
  key = combine(key, (std::uint64_t{s.roi.x} << 48) ^ (std::uint64_t{s.roi.y} << 32) ^
                         (std::uint64_t{s.roi.width} << 16) ^ s.roi.height);
  key = combine(key, s.format == drivers::PixelFormat::Mono16 ? 16 : 8);
  key = combine(key, world_->next_occurrence(key));

  drivers::Frame frame;
  frame.width = s.roi.width;
  frame.height = s.roi.height;
  frame.format = s.format;
  model_.digitize(expected, s, key, frame.pixels);
  frame.meta.sequence = exposure.sequence;
  frame.meta.detector_time_s = exposure.end_s;
  if (world_->faults().at(FaultKind::WrongSizeFrame, static_cast<long long>(exposure.sequence))) {
    frame.height = std::max<std::uint32_t>(1, frame.height / 2);  // a truncated transfer
    frame.pixels.resize(frame.expected_bytes());
  }
  return frame;
}

}  // namespace pinhole::sim
