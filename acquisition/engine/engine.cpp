#include "pinhole/acquisition/engine/engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/acquisition/plan/schedule.hpp"
#include "pinhole/drivers/device_error.hpp"

namespace pinhole::acquisition {

namespace {
constexpr double kMovePollS = 0.0005;   // how often a moving stage is asked whether it stopped
constexpr double kMoveTimeoutS = 30.0;  // a z move that takes longer than this has stalled
constexpr int kGrabAttempts = 3;        // a frame timeout is retried (re-triggered) this often
}  // namespace

Engine::Engine(Instrument& instrument, const ScanPlan& plan) : instrument_(instrument), plan_(plan) {}

int Engine::frames_planned(const ScanPlan& plan) {
  return plan.grid.slices * static_cast<int>(plan.channels.size());
}

void Engine::wait_for_move(double z_um) {
  drivers::Stage& stage = *instrument_.stage;
  drivers::Clock& clock = *instrument_.clock;
  const double move_start = clock.now_s();
  while (stage.is_moving()) {
    if (clock.now_s() - move_start > kMoveTimeoutS) {
      stage.stop();
      throw drivers::DeviceError(stage.name(), fmt::format("move_to({:.4f} um)", z_um),
                                 fmt::format("still moving after {} s", kMoveTimeoutS));
    }
    clock.sleep_for_s(kMovePollS);
  }
}

void Engine::move_and_settle(double z_um) {
  drivers::Stage& stage = *instrument_.stage;
  drivers::Clock& clock = *instrument_.clock;
  // The first move of a scan comes from an unknown direction, so it is compensated too.
  if (plan_.backlash.enabled && (!last_target_um_ || z_um < *last_target_um_)) {
    const double below = std::max(z_um - plan_.backlash.overshoot_um, stage.limits().min_um);
    stage.move_to(below);
    wait_for_move(below);
  }
  stage.move_to(z_um);
  wait_for_move(z_um);
  last_target_um_ = z_um;
  clock.sleep_for_s(plan_.settle.time_ms / 1000.0);
  if (plan_.settle.tolerance_um > 0) {
    const double wait_start = clock.now_s();
    for (;;) {
      const double error = std::abs(stage.position_um() - z_um);
      if (error < plan_.settle.tolerance_um) break;
      if ((clock.now_s() - wait_start) * 1000.0 > plan_.settle.timeout_ms) {
        throw drivers::DeviceError(
            stage.name(), fmt::format("settle at {:.4f} um", z_um),
            fmt::format("read-back {:.4f} um is {:.4f} um off after {} ms (tolerance {} um)",
                        stage.position_um(), error, plan_.settle.timeout_ms,
                        plan_.settle.tolerance_um));
      }
      clock.sleep_for_s(kMovePollS);
    }
  }
}

void Engine::apply_channel(const ChannelPlan& channel) {
  drivers::Detector& detector = *instrument_.detector;
  if (detector_running_) {
    detector.stop();
    detector_running_ = false;
  }
  instrument_.light_path->configure(channel.light);
  detector.configure(channel.detector);
  detector.start();
  detector_running_ = true;
}

drivers::Frame Engine::grab_one(EngineOutcome& outcome) {
  drivers::Detector& detector = *instrument_.detector;
  for (int attempt = 1;; ++attempt) {
    try {
      detector.trigger();
      return detector.grab(std::chrono::milliseconds(plan_.frame_timeout_ms));
    } catch (const drivers::TimeoutError& e) {
      if (attempt >= kGrabAttempts) throw;
      ++outcome.grab_retries;
      spdlog::warn("{} (attempt {} of {}), retrying", e.what(), attempt, kGrabAttempts);
    }
  }
}

namespace {
// Combines N frames of one z into one: mean rounded to nearest, or sum clipped.
void combine_into(drivers::Frame& first, const std::vector<drivers::Frame>& rest, bool sum) {
  const std::size_t n = std::size_t{first.width} * first.height;
  const bool wide = first.format == drivers::PixelFormat::Mono16;
  const std::uint32_t max = wide ? 65535u : 255u;
  const std::uint32_t count = static_cast<std::uint32_t>(rest.size() + 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t x = i % first.width, y = static_cast<std::uint32_t>(i / first.width);
    std::uint32_t total = first.value(x, y);
    for (const auto& f : rest) total += f.value(x, y);
    const std::uint32_t v = sum ? std::min(total, max) : (total + count / 2) / count;
    if (wide) {
      const auto v16 = static_cast<std::uint16_t>(v);
      std::memcpy(first.pixels.data() + 2 * i, &v16, 2);
    } else {
      first.pixels[i] = static_cast<std::uint8_t>(v);
    }
  }
}
}  // namespace

FramePtr Engine::acquire(const ChannelPlan& channel, int channel_index, int pass, int pass_slice,
                     int grid_index, double z_commanded_um, double z_readback_um,
                     EngineOutcome& outcome) {
  drivers::Detector& detector = *instrument_.detector;
  auto frame = std::make_shared<drivers::Frame>(grab_one(outcome));
  std::vector<drivers::Frame> more;
  for (int i = 1; i < channel.averaging.frames; ++i) more.push_back(grab_one(outcome));
  const drivers::Roi& roi = channel.detector.roi;
  if (frame->width != roi.width || frame->height != roi.height ||
      frame->format != channel.detector.format ||
      frame->pixels.size() != frame->expected_bytes()) {
    throw drivers::DeviceError(
        detector.name(), "grab",
        fmt::format("frame of {}x{} {} ({} bytes), expected {}x{} {}", frame->width,
                    frame->height, to_string(frame->format), frame->pixels.size(), roi.width,
                    roi.height, to_string(channel.detector.format)));
  }
  for (const auto& f : more) {
    if (f.width != frame->width || f.height != frame->height || f.format != frame->format ||
        f.pixels.size() != frame->expected_bytes()) {
      throw drivers::DeviceError(detector.name(), "grab", "frames of one average differ in size");
    }
  }
  if (!more.empty()) combine_into(*frame, more, channel.averaging.sum);
  drivers::FrameMeta& m = frame->meta;
  m.channel = channel.name;
  m.channel_index = channel_index;
  m.pass = pass;
  m.pass_slice = pass_slice;
  m.grid_index = grid_index;
  m.z_commanded_um = z_commanded_um;
  m.z_readback_um = z_readback_um;
  m.exposure_us = channel.detector.exposure_us;
  m.gain = channel.detector.gain;
  m.offset = channel.detector.offset;
  m.laser_line_nm = channel.light.laser_line_nm;
  m.laser_power_pct = channel.light.laser_power_pct;
  m.scan_time_s = instrument_.clock->now_s() - scan_start_s_;
  return frame;
}

EngineOutcome Engine::run(FrameBus& bus, ScanControl& control) {
  EngineOutcome outcome;
  outcome.frames_planned = frames_planned(plan_);
  drivers::Clock& clock = *instrument_.clock;
  scan_start_s_ = outcome.started_s = clock.now_s();
  active_channel_ = -1;
  last_target_um_.reset();
  try {
    for (const double z : {plan_.grid.start_um, plan_.grid.stop_um()}) {
      if (!instrument_.stage->limits().contains(z)) {
        throw drivers::DeviceError(instrument_.stage->name(), "plan check",
                                   fmt::format("z {} um is outside the travel [{}, {}] um", z,
                                               instrument_.stage->limits().min_um,
                                               instrument_.stage->limits().max_um));
      }
    }
    for (const ScheduleStep& step : build_schedule(plan_)) {
      while (control.pause && !control.cancel) {
        clock.sleep_for_s(0.01);
        // A simulated clock returns at once; without this a paused scan spins a core.
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      if (control.cancel) {
        outcome.state = ScanState::Cancelled;
        outcome.reason = "cancelled by request";
        break;
      }
      move_and_settle(step.z_um);
      const double z_readback = instrument_.stage->position_um();
      for (const int c : step.channels) {
        if (c != active_channel_) {
          apply_channel(plan_.channels[c]);
          active_channel_ = c;
        }
        bus.publish(acquire(plan_.channels[c], c, step.pass, step.pass_slice, step.grid_index,
                            step.z_um, z_readback, outcome));
        ++outcome.frames_published;
      }
    }
    if (outcome.state == ScanState::Running) outcome.state = ScanState::Completed;
  } catch (const std::exception& e) {
    outcome.state = ScanState::Failed;
    outcome.reason = e.what();
    spdlog::error("scan '{}' failed: {}", plan_.name, e.what());
  }
  if (detector_running_) {
    try {
      instrument_.detector->stop();
    } catch (const std::exception& e) {
      spdlog::warn("stopping {} after the scan: {}", instrument_.detector->name(), e.what());
    }
    detector_running_ = false;
  }
  outcome.finished_s = clock.now_s();
  return outcome;
}

}  // namespace pinhole::acquisition
