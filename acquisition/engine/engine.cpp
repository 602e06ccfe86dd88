#include "pinhole/acquisition/engine/engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/acquisition/engine/frame_averaging.hpp"
#include "pinhole/acquisition/plan/schedule.hpp"
#include "pinhole/drivers/device_error.hpp"

namespace pinhole::acquisition {

namespace {
constexpr double kMovePollS = 0.0005;   // how often a moving stage is asked whether it stopped
constexpr double kMoveTimeoutS = 30.0;  // a z move that takes longer than this has stalled

// A fault whose retries are used up: carries its record to Engine::run.
class ScanFault : public std::runtime_error {
 public:
  explicit ScanFault(FaultRecord r) : std::runtime_error(r.message), record(std::move(r)) {}
  FaultRecord record;
};

// A move that did not end where and when it should; retried by move_and_settle.
class MoveFault : public std::runtime_error {
 public:
  MoveFault(std::string k, const std::string& what) : std::runtime_error(what), kind(std::move(k)) {}
  std::string kind;
};
}  // namespace

Engine::Engine(Instrument& instrument, const ScanPlan& plan) : instrument_(instrument), plan_(plan) {}

int Engine::frames_planned(const ScanPlan& plan) {
  return plan.grid.slices * static_cast<int>(plan.channels.size());
}

FaultRecord Engine::fault(std::string kind, std::string device, std::string message, int retries,
                          bool recovered) const {
  FaultRecord r;
  r.kind = std::move(kind);
  r.device = std::move(device);
  r.message = std::move(message);
  r.grid_index = where_.grid_index;
  r.pass = where_.pass;
  r.pass_slice = where_.pass_slice;
  r.channel = where_.channel;
  r.z_um = where_.z_um;
  r.retries = retries;
  r.recovered = recovered;
  return r;
}

namespace {
// One incident's record while it is being retried: added at the first retry,
// updated at each later one, dropped when the retries run out (the ScanFault
// that ends the scan carries it instead).
class Incident {
 public:
  explicit Incident(std::vector<FaultRecord>& faults) : faults_(faults) {}
  void retrying(const FaultRecord& r) {
    if (index_ == kNone) {
      index_ = faults_.size();
      faults_.push_back(r);
    } else {
      faults_[index_].retries = r.retries;
      faults_[index_].message = r.message;
    }
  }
  void give_up() {
    if (index_ != kNone) faults_.erase(faults_.begin() + static_cast<std::ptrdiff_t>(index_));
    index_ = kNone;
  }

 private:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::vector<FaultRecord>& faults_;
  std::size_t index_ = kNone;
};
}  // namespace

void Engine::wait_for_move(double z_um) {
  drivers::Stage& stage = *instrument_.stage;
  drivers::Clock& clock = *instrument_.clock;
  const double move_start = clock.now_s();
  while (stage.is_moving()) {
    if (clock.now_s() - move_start > kMoveTimeoutS) {
      stage.stop();
      throw MoveFault("stage_stall", drivers::DeviceError(stage.name(), fmt::format("move_to({:.4f} um)", z_um),
                                                          fmt::format("still moving after {} s", kMoveTimeoutS))
                                         .what());
    }
    clock.sleep_for_s(kMovePollS);
  }
}

void Engine::move_once(double z_um) {
  drivers::Stage& stage = *instrument_.stage;
  drivers::Clock& clock = *instrument_.clock;
  const auto move = [&](double target) {
    try {
      stage.move_to(target);
    } catch (const drivers::TimeoutError& e) {
      throw MoveFault("stage_timeout", e.what());
    }
    wait_for_move(target);
  };
  // The first move of a scan comes from an unknown direction, so it is compensated too.
  if (plan_.backlash.enabled && (!last_target_um_ || z_um < *last_target_um_)) {
    move(std::max(z_um - plan_.backlash.overshoot_um, stage.limits().min_um));
  }
  move(z_um);
  last_target_um_ = z_um;
  clock.sleep_for_s(plan_.settle.time_ms / 1000.0);
  if (plan_.settle.tolerance_um > 0) {
    const double wait_start = clock.now_s();
    for (;;) {
      const double error = std::abs(stage.position_um() - z_um);
      if (error < plan_.settle.tolerance_um) break;
      if ((clock.now_s() - wait_start) * 1000.0 > plan_.settle.timeout_ms) {
        throw MoveFault("position_error",
                        drivers::DeviceError(
                            stage.name(), fmt::format("settle at {:.4f} um", z_um),
                            fmt::format("read-back {:.4f} um is {:.4f} um off after {} ms (tolerance {} um)",
                                        stage.position_um(), error, plan_.settle.timeout_ms,
                                        plan_.settle.tolerance_um))
                            .what());
      }
      clock.sleep_for_s(kMovePollS);
    }
  }
}

void Engine::move_and_settle(double z_um, EngineOutcome& outcome) {
  const std::string stage = instrument_.stage->name();
  Incident incident(outcome.faults);
  for (int attempt = 1;; ++attempt) {
    try {
      move_once(z_um);
      return;
    } catch (const MoveFault& e) {
      if (attempt >= kAttempts) {
        incident.give_up();
        throw ScanFault(fault(e.kind, stage, e.what(), attempt - 1, false));
      }
      spdlog::warn("{} (attempt {} of {}), moving again", e.what(), attempt, kAttempts);
      // Approach afresh, from below when compensating backlash, as if the stage were unknown.
      last_target_um_.reset();
      incident.retrying(fault(e.kind, stage, e.what(), attempt, true));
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

void Engine::rearm_detector() {
  // A late frame still queued would otherwise be taken for the next slice's.
  instrument_.detector->stop();
  detector_running_ = false;
  instrument_.detector->start();
  detector_running_ = true;
}

drivers::Frame Engine::grab_one(EngineOutcome& outcome) {
  drivers::Detector& detector = *instrument_.detector;
  Incident incident(outcome.faults);
  for (int attempt = 1;; ++attempt) {
    try {
      detector.trigger();
      return detector.grab(std::chrono::milliseconds(plan_.frame_timeout_ms));
    } catch (const drivers::TimeoutError& e) {
      if (attempt >= kAttempts) {
        incident.give_up();
        throw ScanFault(fault("frame_timeout", detector.name(), e.what(), attempt - 1, false));
      }
      ++outcome.grab_retries;
      incident.retrying(fault("frame_timeout", detector.name(), e.what(), attempt, true));
      spdlog::warn("{} (attempt {} of {}), re-arming the detector and retrying", e.what(), attempt, kAttempts);
      rearm_detector();
    }
  }
}

drivers::Frame Engine::grab_checked(const ChannelPlan& channel, EngineOutcome& outcome) {
  drivers::Detector& detector = *instrument_.detector;
  const drivers::Roi& roi = channel.detector.roi;
  Incident incident(outcome.faults);
  for (int attempt = 1;; ++attempt) {
    drivers::Frame frame = grab_one(outcome);
    if (frame.width == roi.width && frame.height == roi.height && frame.format == channel.detector.format &&
        frame.pixels.size() == frame.expected_bytes()) {
      return frame;
    }
    const std::string what =
        drivers::DeviceError(detector.name(), "grab",
                             fmt::format("frame of {}x{} {} ({} bytes), expected {}x{} {}", frame.width,
                                         frame.height, to_string(frame.format), frame.pixels.size(), roi.width,
                                         roi.height, to_string(channel.detector.format)))
            .what();
    if (attempt >= kAttempts) {
      incident.give_up();
      throw ScanFault(fault("wrong_size_frame", detector.name(), what, attempt - 1, false));
    }
    incident.retrying(fault("wrong_size_frame", detector.name(), what, attempt, true));
    spdlog::warn("{} (attempt {} of {}): discarded, taking the frame again", what, attempt, kAttempts);
  }
}

FramePtr Engine::acquire(const ChannelPlan& channel, int channel_index, int pass, int pass_slice,
                     int grid_index, double z_commanded_um, double z_readback_um,
                     EngineOutcome& outcome) {
  auto frame = std::make_shared<drivers::Frame>(grab_checked(channel, outcome));
  std::vector<drivers::Frame> more;
  for (int i = 1; i < channel.averaging.frames; ++i) more.push_back(grab_checked(channel, outcome));
  if (!more.empty()) combine_frames(*frame, more, channel.averaging.sum);
  drivers::FrameMeta& m = frame->meta;
  m.channel = channel.name;
  m.channel_index = channel_index;
  m.pass = pass;
  m.pass_slice = pass_slice;
  m.grid_index = grid_index;
  m.z_commanded_um = z_commanded_um;
  m.z_readback_um = z_readback_um;
  // A point scanner exposes each pixel for its dwell, never the frame as a camera does.
  m.exposure_us = channel.detector.pixel_dwell_us > 0 ? channel.detector.pixel_dwell_us : channel.detector.exposure_us;
  m.gain = channel.detector.gain;
  m.offset = channel.detector.offset;
  m.laser_line_nm = channel.light.laser_line_nm;
  m.laser_power_pct = channel.light.laser_power_pct;
  m.scan_time_s = instrument_.clock->now_s() - scan_start_s_;
  // Which devices made it, for the stack's OME Instrument (the camera drivers name themselves).
  const drivers::Detector& detector = *instrument_.detector;
  if (m.detector.empty()) {
    m.detector = {detector.driver(), detector.name(), detector.identity(), detector.detector_type()};
  }
  const drivers::Stage& stage = *instrument_.stage;
  m.stage = {stage.driver(), stage.name(), stage.identity(), ""};
  m.objective = instrument_.objective;
  return frame;
}

EngineOutcome Engine::run(FrameBus& bus, ScanControl& control) {
  EngineOutcome outcome;
  outcome.frames_planned = frames_planned(plan_);
  outcome.last_frame_at.assign(plan_.channels.size(), std::nullopt);
  drivers::Clock& clock = *instrument_.clock;
  scan_start_s_ = outcome.started_s = clock.now_s();
  active_channel_ = -1;
  last_target_um_.reset();
  where_ = {};
  try {
    // A grid relative to the focus is anchored where the stage stands as the scan starts.
    const ZGrid grid = plan_.grid.anchored_at(instrument_.stage->position_um());
    if (plan_.grid.relative_to_focus) outcome.focus_um = grid.start_um - plan_.grid.start_um;
    for (const double z : {grid.start_um, grid.stop_um()}) {
      if (!instrument_.stage->limits().contains(z)) {
        throw drivers::DeviceError(instrument_.stage->name(), "plan check",
                                   fmt::format("z {} um is outside the travel [{}, {}] um", z,
                                               instrument_.stage->limits().min_um,
                                               instrument_.stage->limits().max_um));
      }
    }
    for (const ScheduleStep& step : build_schedule(plan_, grid)) {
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
      where_ = {step.grid_index, step.pass, step.pass_slice, "", step.z_um};
      move_and_settle(step.z_um, outcome);
      const double z_readback = instrument_.stage->position_um();
      for (const int c : step.channels) {
        where_.channel = plan_.channels[c].name;
        if (c != active_channel_) {
          apply_channel(plan_.channels[c]);
          active_channel_ = c;
        }
        FramePtr frame = acquire(plan_.channels[c], c, step.pass, step.pass_slice, step.grid_index, step.z_um,
                                 z_readback, outcome);
        outcome.last_frame_at[static_cast<std::size_t>(c)] = outcome.scan_last_frame_at =
            std::chrono::steady_clock::now();
        bus.publish(frame);
        ++outcome.frames_published;
      }
    }
    if (outcome.state == ScanState::Running) outcome.state = ScanState::Completed;
  } catch (const ScanFault& e) {
    outcome.state = ScanState::Failed;
    outcome.reason = e.what();
    outcome.faults.push_back(e.record);
    spdlog::error("scan '{}' aborted at slice {} after {} retries: {}", plan_.name, e.record.grid_index,
                  e.record.retries, e.what());
  } catch (const SinkFailure& e) {
    outcome.state = ScanState::Failed;
    outcome.reason = e.what();
    outcome.faults.push_back(fault(e.disk_full() ? "disk_full" : "sink_failed", e.sink(), e.what(), 0, false));
    spdlog::error("scan '{}' aborted at slice {}: {}", plan_.name, where_.grid_index, e.what());
  } catch (const drivers::DeviceError& e) {
    outcome.state = ScanState::Failed;
    outcome.reason = e.what();
    outcome.faults.push_back(fault("device_error", e.device(), e.what(), 0, false));
    spdlog::error("scan '{}' aborted at slice {}: {}", plan_.name, where_.grid_index, e.what());
  } catch (const std::exception& e) {
    outcome.state = ScanState::Failed;
    outcome.reason = e.what();
    spdlog::error("scan '{}' failed: {}", plan_.name, e.what());
  }
  // Back to the focus, so the next relative scan (of a series, of the daemon's
  // queue) is anchored at the same place, not at the top of this stack.
  if (outcome.focus_um && outcome.state != ScanState::Failed) {
    try {
      move_once(*outcome.focus_um);
    } catch (const std::exception& e) {
      spdlog::warn("returning {} to the focus {:.4f} um: {}", instrument_.stage->name(), *outcome.focus_um, e.what());
    }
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
