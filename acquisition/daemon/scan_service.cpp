#include "pinhole/acquisition/daemon/scan_service.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/acquisition/daemon/api_error.hpp"
#include "pinhole/acquisition/daemon/frame_tap_sink.hpp"
#include "pinhole/acquisition/daemon/scan_id.hpp"
#include "pinhole/acquisition/engine/scan_recovery.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/engine/stack_writer_sink.hpp"
#include "pinhole/acquisition/storage/free_space.hpp"
#include "pinhole/acquisition/report/report.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/drivers/config_node.hpp"

namespace pinhole::acquisition::daemon {

namespace fs = std::filesystem;

struct ScanService::Job {
  ScanStatus status;
  std::optional<ScanPlan> plan;  // absent for scans that will not run again
  std::shared_ptr<EventStream> events = std::make_shared<EventStream>();
  std::shared_ptr<ScanControl> control = std::make_shared<ScanControl>();
  bool cancel_requested = false;  // by a client, as opposed to the daemon stopping
  std::map<std::string, FramePtr> latest;
};

namespace {

JobState job_state_of(ScanState state) {
  switch (state) {
    case ScanState::Completed: return JobState::Done;
    case ScanState::Cancelled: return JobState::Cancelled;
    case ScanState::Failed:
    case ScanState::Running: break;
  }
  return JobState::Failed;
}

nlohmann::json measurement_summary(const std::string& channel, const processing::MeasurementResult& r) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : r.objects) objects.push_back(object_json(channel, o));
  return {{"iso", r.iso}, {"slabs_measured", r.slabs_measured}, {"objects", objects}};
}

std::string first_file_ending(const fs::path& dir, const std::string& suffix) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return name;
    }
  }
  return "";
}

// Names of the stack, report and partial stack the scan left in its folder.
void list_files(ScanStatus& status, const fs::path& dir) {
  status.stack_file = first_file_ending(dir, ".ome.tif");
  status.report_file = first_file_ending(dir, ".report.json");
  status.partial_stack_file = first_file_ending(dir, ".ome.tif.partial");
}

nlohmann::json device_snapshot(Instrument& instrument) {
  nlohmann::json devices = nlohmann::json::array();
  if (instrument.stage) {
    const auto limits = instrument.stage->limits();
    devices.push_back({{"role", "stage"}, {"name", instrument.stage->name()},
                       {"driver", instrument.stage->driver()},
                       {"properties", {{"travel_um", {limits.min_um, limits.max_um}}}}});
  }
  if (instrument.detector) {
    const auto s = instrument.detector->settings();
    devices.push_back({{"role", "detector"}, {"name", instrument.detector->name()},
                       {"driver", instrument.detector->driver()},
                       {"properties", {{"roi", {{"x", s.roi.x}, {"y", s.roi.y}, {"width", s.roi.width}, {"height", s.roi.height}}},
                                       {"format", std::string(drivers::to_string(s.format))},
                                       {"pixel_um", instrument.pixel_um}}}});
  }
  if (instrument.light_path) {
    devices.push_back({{"role", "light_path"}, {"name", instrument.light_path->name()},
                       {"driver", instrument.light_path->driver()},
                       {"properties", {{"laser_lines_nm", instrument.light_path->laser_lines_nm()}}}});
  }
  return devices;
}

}  // namespace

ScanService::ScanService(Instrument& instrument, const StateStore& store, ServiceOptions options)
    : instrument_(instrument), store_(store), options_(std::move(options)),
      device_snapshot_(device_snapshot(instrument)), instrument_name_(instrument.name),
      instrument_description_(instrument.description), instrument_profile_(instrument.profile.string()),
      pixel_um_(instrument.pixel_um) {}

ScanService::~ScanService() { stop(false); }

ScanService::Job& ScanService::job(const std::string& id) {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) throw ApiError(404, fmt::format("no scan with id '{}'", id));
  return *it->second;
}

const ScanService::Job& ScanService::job(const std::string& id) const {
  return const_cast<ScanService*>(this)->job(id);
}

void ScanService::publish_state(Job& job) { job.events->publish("state", to_json(job.status)); }

void ScanService::start() {
  recover();
  worker_ = std::thread([this] { work(); });
}

void ScanService::recover() {
  std::lock_guard lock(mutex_);
  for (StoredScan& stored : store_.load_all()) {
    auto job = std::make_unique<Job>();
    job->status = std::move(stored.status);
    ScanStatus& status = job->status;
    const fs::path dir = store_.scan_dir(status.id);
    next_sequence_ = std::max(next_sequence_, scan_id_sequence(status.id) + 1);
    if (!stored.problem.empty()) {
      status.state = JobState::Failed;
      status.reason = stored.problem;
      list_files(status, dir);
    } else if (status.state == JobState::Running) {
      status.state = JobState::Failed;
      status.paused = false;
      status.reason = "pinholed stopped while this scan was running (crash or kill); its partial data is kept";
      status.finished_at = utc_timestamp_now();
      // What `pinhole recover` does: the planes completely written become the scan's stack.
      for (const fs::path& partial : partial_stacks_in(dir)) {
        try {
          const RecoveredScan r = recover_scan(partial);
          status.partial_planes += r.stack.planes_recovered;
          status.notes.push_back(fmt::format("recovered {} planes from {} into {}", r.stack.planes_recovered,
                                             partial.filename().string(), r.stack.stack.path.filename().string()));
        } catch (const std::exception& e) {
          status.notes.push_back(fmt::format("partial stack not recoverable, kept as it is: {}", e.what()));
        }
      }
      list_files(status, dir);
      if (status.partial_planes > 0) status.reason += fmt::format("; {} planes recovered", status.partial_planes);
      spdlog::warn("scan {} was running when pinholed stopped; marked failed ({} planes recovered into {})",
                   status.id, status.partial_planes, status.stack_file);
    } else if (status.state == JobState::Queued) {
      try {
        job->plan = parse_submitted_plan(stored.plan_text, (dir / "plan.yaml").string(), options_.intake);
        job->plan->source = dir / "plan.yaml";
        queue_.push_back(status.id);
      } catch (const std::exception& e) {
        status.state = JobState::Failed;
        status.reason = fmt::format("queued plan no longer valid: {}", e.what());
      }
    }
    if (is_terminal(job->status.state)) job->events->close();
    store_.save_status(job->status);
    jobs_[job->status.id] = std::move(job);
  }
  if (!jobs_.empty()) spdlog::info("state dir: {} scans, {} queued", jobs_.size(), queue_.size());
}

void ScanService::stop(bool finish_running) {
  {
    std::lock_guard lock(mutex_);
    if (!worker_.joinable()) return;
    stopping_ = true;
    finish_running_on_stop_ = finish_running;
    if (!finish_running && !running_id_.empty()) jobs_.at(running_id_)->control->cancel = true;
  }
  wake_.notify_all();
  worker_.join();
  std::lock_guard lock(mutex_);
  for (auto& [id, job] : jobs_) job->events->close();
}

ScanStatus ScanService::submit(const std::string& plan_text) {
  ScanPlan plan = parse_submitted_plan(plan_text, "request body", options_.intake);
  std::lock_guard lock(mutex_);
  if (stopping_) throw ApiError(503, "pinholed is stopping; submit again after it restarts");
  if (queue_.size() >= options_.max_queued) {
    throw ApiError(503, fmt::format("the queue already holds {} scans; try again later", queue_.size()));
  }
  try {
    require_free_space(store_.scan_dir(make_scan_id(next_sequence_, plan.name)).parent_path(),
                       planned_scan_bytes(plan, pixel_um_));
  } catch (const InsufficientSpace& e) {
    throw ApiError(409, e.what());  // the request is fine; the state dir's disk is not
  }
  auto job = std::make_unique<Job>();
  ScanStatus& status = job->status;
  status.id = make_scan_id(next_sequence_++, plan.name);
  status.plan_name = plan.name;
  for (const auto& c : plan.channels) status.channels.push_back(c.name);
  status.frames_planned = Engine::frames_planned(plan);
  status.passes = plan.passes.count;
  status.submitted_at = utc_timestamp_now();
  status.notes.push_back(fmt::format("runs on {} ({}), the instrument of this daemon", instrument_name_,
                                     options_.intake.hardware_profile.string()));
  plan.source = store_.scan_dir(status.id) / "plan.yaml";
  job->plan = std::move(plan);
  store_.create_scan(status, plan_text);
  publish_state(*job);
  spdlog::info("scan {} queued ({} frames)", status.id, status.frames_planned);
  const std::string id = status.id;
  const ScanStatus copy = status;
  jobs_[id] = std::move(job);
  queue_.push_back(id);
  ++totals_.scans_submitted;
  wake_.notify_all();
  return copy;
}

std::vector<ScanStatus> ScanService::list() const {
  std::lock_guard lock(mutex_);
  std::vector<ScanStatus> out;
  for (const auto& [id, job] : jobs_) out.push_back(job->status);
  return out;
}

ScanStatus ScanService::status(const std::string& id) const {
  std::lock_guard lock(mutex_);
  return job(id).status;
}

ScanStatus ScanService::cancel(const std::string& id) {
  std::lock_guard lock(mutex_);
  Job& j = job(id);
  if (is_terminal(j.status.state)) {
    throw ApiError(409, fmt::format("scan {} already ended ({})", id, to_string(j.status.state)));
  }
  if (j.status.state == JobState::Queued) {
    queue_.erase(std::remove(queue_.begin(), queue_.end(), id), queue_.end());
    j.status.state = JobState::Cancelled;
    j.status.reason = "cancelled before it started";
    j.status.finished_at = utc_timestamp_now();
    j.plan.reset();
    store_.save_status(j.status);
    publish_state(j);
    j.events->close();
  } else {
    j.cancel_requested = true;
    j.control->cancel = true;  // the engine stops at the next slice boundary
  }
  spdlog::info("scan {}: cancel requested", id);
  return j.status;
}

ScanStatus ScanService::pause(const std::string& id) {
  std::lock_guard lock(mutex_);
  Job& j = job(id);
  if (j.status.state != JobState::Running) {
    throw ApiError(409, fmt::format("scan {} is {}; only a running scan can be paused", id, to_string(j.status.state)));
  }
  j.control->pause = true;
  if (!j.status.paused) {
    j.status.paused = true;
    publish_state(j);
  }
  return j.status;
}

ScanStatus ScanService::resume(const std::string& id) {
  std::lock_guard lock(mutex_);
  Job& j = job(id);
  if (j.status.state != JobState::Running || !j.status.paused) {
    throw ApiError(409, fmt::format("scan {} is not paused", id));
  }
  j.control->pause = false;
  j.status.paused = false;
  publish_state(j);
  return j.status;
}

Subscription ScanService::subscribe(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const Job& j = job(id);
  // Under the same lock events are published with, so nothing falls between the two.
  return {to_json(j.status), j.events, j.events->next_sequence()};
}

void ScanService::follower_joined() {
  std::lock_guard lock(mutex_);
  ++totals_.event_followers;
}

void ScanService::follower_left() {
  std::lock_guard lock(mutex_);
  --totals_.event_followers;
}

FramePtr ScanService::latest_frame(const std::string& id, const std::string& channel) const {
  std::lock_guard lock(mutex_);
  const Job& j = job(id);
  const std::string name = channel.empty() && !j.status.channels.empty() ? j.status.channels.front() : channel;
  if (std::find(j.status.channels.begin(), j.status.channels.end(), name) == j.status.channels.end()) {
    throw ApiError(404, fmt::format("scan {} has no channel '{}' (channels: {})", id, name,
                                    fmt::join(j.status.channels, ", ")));
  }
  const auto it = j.latest.find(name);
  if (it == j.latest.end()) {
    throw ApiError(404, j.status.state == JobState::Queued
                            ? fmt::format("scan {} has not started yet", id)
                            : fmt::format("no frame of channel '{}' in memory (frames are kept for the latest scan "
                                          "only; the stack holds them all)", name));
  }
  return it->second;
}

fs::path ScanService::scan_dir(const std::string& id) const {
  std::lock_guard lock(mutex_);
  job(id);  // 404 for unknown ids before any path is formed
  return store_.scan_dir(id);
}

nlohmann::json ScanService::devices() const {
  std::lock_guard lock(mutex_);
  nlohmann::json out = device_snapshot_;
  const bool busy = !running_id_.empty();
  for (auto& d : out) {
    d["state"] = busy ? "scanning" : "idle";
    if (busy) d["scan"] = running_id_;
  }
  if (busy) {
    const Job& j = *jobs_.at(running_id_);
    for (const auto& [channel, frame] : j.latest) {
      out[0]["properties"]["last_z_readback_um"] = frame->meta.z_readback_um;
      break;
    }
  }
  return {{"instrument", instrument_name_}, {"description", instrument_description_},
          {"profile", instrument_profile_}, {"devices", out}};
}

ServiceCounters ScanService::counters() const {
  std::lock_guard lock(mutex_);
  ServiceCounters c = totals_;
  for (JobState s : {JobState::Queued, JobState::Running, JobState::Done, JobState::Failed, JobState::Cancelled}) {
    c.scans_by_state[s] = 0;
  }
  for (const auto& [id, job] : jobs_) ++c.scans_by_state[job->status.state];
  c.queue_depth = static_cast<int>(queue_.size());
  return c;
}

void ScanService::work() {
  for (;;) {
    Job* next = nullptr;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      next = jobs_.at(queue_.front()).get();
      queue_.pop_front();
      running_id_ = next->status.id;
    }
    run(*next);
  }
}

void ScanService::on_frame(Job& j, const FramePtr& frame) {
  std::lock_guard lock(mutex_);
  j.latest[frame->meta.channel] = frame;
  ++j.status.frames_done;
  j.status.pass = frame->meta.pass;
  ++totals_.frames_acquired;
  j.events->publish("slice", {{"channel", frame->meta.channel},
                              {"pass", frame->meta.pass},
                              {"pass_slice", frame->meta.pass_slice},
                              {"grid_index", frame->meta.grid_index},
                              {"z_um", frame->meta.z_readback_um},
                              {"scan_time_s", frame->meta.scan_time_s},
                              {"live_volume_um3", j.status.live_volume_um3},
                              {"frames_done", j.status.frames_done},
                              {"frames_planned", j.status.frames_planned}});
}

void ScanService::run(Job& j) {
  {
    std::lock_guard lock(mutex_);
    for (auto& [id, other] : jobs_) other->latest.clear();  // previews of the latest scan only
    j.status.state = JobState::Running;
    j.status.started_at = utc_timestamp_now();
    store_.save_status(j.status);
    publish_state(j);
  }
  spdlog::info("scan {} running", j.status.id);
  ScanOptions options;
  options.out_dir = store_.scan_dir(j.status.id);
  options.extra_sinks.push_back(
      {std::make_shared<FrameTapSink>([this, &j](const FramePtr& f) { on_frame(j, f); }), DeliveryPolicy::Lossless, 64});
  options.on_progress = [this, &j](const ScanProgress& p) {
    std::lock_guard lock(mutex_);
    j.status.scan_time_s = p.scan_time_s;
    j.status.eta_s = p.eta_s;
    j.status.live_volume_um3 = p.live_volume_um3;
  };
  std::string first_measured;  // the channel ScanProgress's live volume follows
  for (const auto& c : j.plan->channels) {
    if (c.measure && first_measured.empty()) first_measured = c.name;
  }
  options.on_measurement = [this, &j, first_measured](const std::string& channel, bool coarse,
                                      const processing::MeasurementResult& r) {
    nlohmann::json summary = measurement_summary(channel, r);
    std::lock_guard lock(mutex_);
    j.status.measurements[channel][coarse ? "coarse" : "final"] = summary;
    if (!coarse && channel == first_measured) {
      double largest = 0;  // the live number ends as the final one, not one frame behind it
      for (const auto& o : r.objects) largest = std::max(largest, o.enclosed_volume_um3);
      j.status.live_volume_um3 = largest;
    }
    summary["channel"] = channel;
    summary["coarse"] = coarse;
    j.events->publish("measurement", summary);
  };
  try {
    if (options_.reopen_instrument) {
      // The old devices go before their context does, then the fresh instrument takes their place.
      instrument_.stage.reset();
      instrument_.detector.reset();
      instrument_.light_path.reset();
      instrument_ = options_.reopen_instrument();
    }
    const ScanResult result = run_scan(*j.plan, instrument_, options, *j.control);
    finish(j, result.outcome.state, result.outcome.reason, result.report);
  } catch (const std::exception& e) {
    spdlog::error("scan {} failed: {}", j.status.id, e.what());
    finish(j, ScanState::Failed, e.what(), nlohmann::json::object());
  }
}

void ScanService::finish(Job& j, ScanState state, const std::string& reason, const nlohmann::json& report) {
  std::lock_guard lock(mutex_);
  ScanStatus& s = j.status;
  s.state = job_state_of(state);
  s.reason = reason;
  if (state == ScanState::Cancelled && !j.cancel_requested) {
    s.reason = "pinholed was asked to stop; the scan ended at a slice boundary";
  }
  s.paused = false;
  s.finished_at = utc_timestamp_now();
  list_files(s, store_.scan_dir(s.id));
  if (report.contains("scan")) {
    const nlohmann::json& scan = report["scan"];
    s.counters = scan.value("counters", nlohmann::json::array());
    for (const auto& c : s.counters) {
      totals_.frames_dropped += c.value("dropped", 0ULL);
      totals_.sink_waits += c.value("waits", 0ULL);
    }
    totals_.grab_retries += scan.value("grab_retries", 0ULL);
  }
  if (state == ScanState::Failed && reason.rfind("sink ", 0) != 0) ++totals_.device_errors;
  j.plan.reset();
  store_.save_status(s);
  if (s.state == JobState::Failed) j.events->publish("error", {{"message", s.reason}});
  publish_state(j);
  j.events->close();
  running_id_.clear();
  spdlog::info("scan {} {}{}{}", s.id, to_string(s.state), s.reason.empty() ? "" : ": ", s.reason);
}

}  // namespace pinhole::acquisition::daemon
