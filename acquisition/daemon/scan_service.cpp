#include "pinhole/acquisition/daemon/scan_service.hpp"

#include <fmt/format.h>
#include <malloc.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "instrument_snapshot.hpp"
#include "pinhole/acquisition/daemon/api_error.hpp"
#include "pinhole/acquisition/daemon/frame_tap_sink.hpp"
#include "pinhole/acquisition/daemon/live_event.hpp"
#include "pinhole/acquisition/daemon/scan_id.hpp"
#include "pinhole/acquisition/engine/instrument_check.hpp"
#include "pinhole/acquisition/engine/scan_recovery.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/engine/stack_writer_sink.hpp"
#include "pinhole/acquisition/engine/time_lapse_runner.hpp"
#include "pinhole/acquisition/report/report.hpp"
#include "pinhole/acquisition/storage/free_space.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "process_figures.hpp"
#include "scan_files.hpp"
#include "scan_job.hpp"

namespace pinhole::acquisition::daemon {

namespace fs = std::filesystem;

namespace {

// What an ended scan's followers get after its state: nothing, the stream is over.
std::shared_ptr<EventStream> closed_stream() {
  static const std::shared_ptr<EventStream> stream = [] {
    auto s = std::make_shared<EventStream>(1);
    s->close();
    return s;
  }();
  return stream;
}

JobState job_state_of(ScanState state) {
  switch (state) {
    case ScanState::Completed:
      return JobState::Done;
    case ScanState::Cancelled:
      return JobState::Cancelled;
    case ScanState::Failed:
    case ScanState::Running:
      break;
  }
  return JobState::Failed;
}

nlohmann::json measurement_summary(const std::string& channel,
                                   const processing::MeasurementResult& r) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : r.objects) objects.push_back(object_json(channel, o));
  return {{"iso", r.iso}, {"slabs_measured", r.slabs_measured}, {"objects", objects}};
}

}  // namespace

ScanService::ScanService(Instrument& instrument, const StateStore& store, ServiceOptions options)
    : instrument_(instrument),
      store_(store),
      options_(std::move(options)),
      device_snapshot_(device_snapshot(instrument)),
      instrument_name_(instrument.name),
      instrument_description_(instrument.description),
      instrument_profile_(instrument.profile.string()),
      pixel_um_(instrument.pixel_um),
      traits_(traits_of(instrument)) {}

ScanService::~ScanService() {
  stop(false);
}

ScanService::Job& ScanService::job(const std::string& id) {
  const auto it = jobs_.find(id);
  if (it != jobs_.end()) return *it->second;
  // Past the history: it ended long ago, which is what a control request needs to hear.
  if (store_.has_scan(id))
    throw ApiError(409, fmt::format("scan {} ended long ago (past pinholed's --history)", id));
  throw ApiError(404, fmt::format("no scan with id '{}'", id));
}

const ScanService::Job& ScanService::job(const std::string& id) const {
  return const_cast<ScanService*>(this)->job(id);
}

void ScanService::publish_state(Job& job) {
  job.events->publish("state", to_json(job.status));
}

void ScanService::save_status(Job& j) {
  try {
    store_.save_status(j.status);
  } catch (const std::exception& e) {
    // A full disk must not take the daemon down; the status in memory stays right.
    spdlog::error("scan {}: cannot save status.json: {}", j.status.id, e.what());
  }
}

void ScanService::retire(Job& j) {
  j.status = summary_of(j.status);
  j.plan.reset();
  j.events = closed_stream();  // followers still streaming keep their own pointer to the old one
  j.control.reset();
  ++ended_in_memory_;
  trim_history();
}

void ScanService::trim_history() {
  // Oldest ended scans first; queued and running ones always stay.
  for (auto it = jobs_.begin(); ended_in_memory_ > options_.history_limit && it != jobs_.end();) {
    if (!is_terminal(it->second->status.state)) {
      ++it;
      continue;
    }
    ++evicted_by_state_[it->second->status.state];
    ++evicted_;
    --ended_in_memory_;
    it = jobs_.erase(it);
  }
}

ScanStatus ScanService::stored_status(const std::string& id,
                                      const std::optional<ScanStatus>& summary) const {
  if (!summary && !store_.has_scan(id))
    throw ApiError(404, fmt::format("no scan with id '{}'", id));
  try {
    ScanStatus full = store_.read_status(id);
    // The summary in memory wins if the file lags behind it (a failed save).
    if (!summary || full.state == summary->state) return full;
  } catch (const std::exception& e) {
    if (!summary) {
      ScanStatus damaged;
      damaged.id = id;
      damaged.state = JobState::Failed;
      damaged.reason =
          fmt::format("{}/status.json cannot be read: {}", store_.scan_dir(id).string(), e.what());
      return damaged;
    }
  }
  ScanStatus s = *summary;
  s.notes.push_back(
      "status.json is missing or out of date; this is the summary pinholed keeps in memory");
  return s;
}

void ScanService::start() {
  recover();
  worker_ = std::thread([this] { work(); });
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
  latest_frames_.clear();
}

void ScanService::require_queue_room(std::size_t n) const {
  if (stopping_) throw ApiError(503, "pinholed is stopping; submit again after it restarts");
  if (queue_.size() + n > options_.max_queued) {
    throw ApiError(
        503,
        n == 1
            ? fmt::format("the queue already holds {} scans; try again later", queue_.size())
            : fmt::format("the series has {} scans and the queue already holds {} of at most {}; "
                          "nothing was queued, try again later",
                          n, queue_.size(), options_.max_queued));
  }
}

Submission ScanService::submit(const std::string& plan_text) {
  {
    // Before any entry is validated: a series the queue cannot take costs one parse, not a
    // validation per entry.
    const std::size_t count = submitted_scan_count(plan_text, "request body");
    std::lock_guard lock(mutex_);
    require_queue_room(count);
  }
  PlanSeries series = parse_submitted_series(plan_text, "request body", options_.intake);
  std::vector<std::vector<std::string>> warnings;  // as `pinhole validate` checks and says it
  for (const ScanPlan& plan : series.scans)
    warnings.push_back(check_plan_on_instrument(plan, traits_));
  std::lock_guard lock(mutex_);
  const std::size_t n = series.scans.size();
  require_queue_room(n);
  std::uint64_t bytes = 0;  // a series must fit as a whole: its scans run one after another
  for (const ScanPlan& plan : series.scans) bytes += planned_time_lapse_bytes(plan, pixel_um_);
  try {
    require_free_space(store_.root() / "scans", bytes);
  } catch (const InsufficientSpace& e) {
    throw ApiError(409, e.what());  // the request is fine; the state dir's disk is not
  }
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < n; ++i)
    ids.push_back(make_scan_id(next_sequence_ + static_cast<int>(i), series.scans[i].name));

  std::vector<std::unique_ptr<Job>> jobs;
  std::vector<std::string> created;
  try {
    for (std::size_t i = 0; i < n; ++i) {
      ScanPlan& plan = series.scans[i];
      auto job = std::make_unique<Job>();
      ScanStatus& status = job->status;
      status.id = ids[i];
      status.plan_name = plan.name;
      for (const auto& c : plan.channels) {
        status.channels.push_back(c.name);
        status.dyes[c.name] = {{"dye", c.dye.name}, {"emission_nm", c.dye.emission.peak_nm}};
      }
      status.frames_planned = Engine::frames_planned(plan);
      status.passes = plan.passes.count;
      status.submitted_at = utc_timestamp_now();
      status.notes.push_back(fmt::format("runs on {} ({}), the instrument of this daemon",
                                         instrument_name_,
                                         options_.intake.hardware_profile.string()));
      for (const std::string& w : warnings[i]) status.notes.push_back("warning: " + w);
      if (series.is_list) {
        status.series = SeriesMembership{series.name, static_cast<int>(i), ids};
        status.notes.push_back(fmt::format("scan {} of {} of series {}", i + 1, n, series.name));
      }
      plan.source = store_.scan_dir(status.id) / "plan.yaml";
      job->plan = std::move(plan);
      store_.create_scan(
          status, plan_text);  // a series member keeps the whole file; series.index picks its entry
      created.push_back(status.id);
      jobs.push_back(std::move(job));
    }
  } catch (const std::exception& e) {
    for (const std::string& id : created)
      store_.remove_scan(id);  // all or nothing: no half-queued series
    spdlog::error("submission of {} scan(s) refused, nothing kept: {}", n, e.what());
    throw ApiError(
        500,
        "pinholed could not store the submission in its state dir (its log says why); nothing was "
        "queued");
  }
  next_sequence_ += static_cast<int>(n);
  Submission out{series.name, series.is_list, {}};
  for (auto& job : jobs) {
    publish_state(*job);
    spdlog::info("scan {} queued ({} frames){}", job->status.id, job->status.frames_planned,
                 series.is_list
                     ? fmt::format(", {} of series {}", job->status.series->index + 1, series.name)
                     : "");
    out.scans.push_back(job->status);
    queue_.push_back(job->status.id);
    const std::string id = job->status.id;
    jobs_[id] = std::move(job);
    ++totals_.scans_submitted;
  }
  wake_.notify_all();
  return out;
}

ScanPage ScanService::list(const ListQuery& query) const {
  std::lock_guard lock(mutex_);
  ScanPage page;
  page.evicted = static_cast<std::size_t>(evicted_);
  const auto visit = [&](const Job& j) {
    const ScanStatus& s = j.status;
    if (query.state && s.state != *query.state) return;
    ++page.total;
    if (query.after) {
      const int n = scan_id_sequence(s.id);
      if (query.newest_first ? n >= *query.after : n <= *query.after) return;
    }
    if (page.scans.size() < query.limit) {
      page.scans.push_back(summary_of(s));
    } else if (page.next_after.empty()) {
      page.next_after = page.scans.back().id;  // one more follows
    }
  };
  if (query.newest_first) {
    for (auto it = jobs_.rbegin(); it != jobs_.rend(); ++it) visit(*it->second);
  } else {
    for (const auto& [id, j] : jobs_) visit(*j);
  }
  return page;
}

ScanStatus ScanService::status(const std::string& id) const {
  std::optional<ScanStatus> summary;
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it != jobs_.end()) {
      if (!is_terminal(it->second->status.state))
        return it->second->status;  // live: memory has it all
      summary = it->second->status;
    }
  }
  return stored_status(id, summary);  // the file read happens outside the lock
}

ScanStatus ScanService::cancel(const std::string& id) {
  std::lock_guard lock(mutex_);
  Job& j = job(id);
  if (is_terminal(j.status.state)) {
    throw ApiError(409, fmt::format("scan {} already ended ({})", id, to_string(j.status.state)));
  }
  spdlog::info("scan {}: cancel requested", id);
  if (j.status.state == JobState::Queued) {
    const ScanStatus ended = cancel_queued(j, "cancelled before it started");
    stop_rest_of_series(ended);
    return ended;
  }
  j.cancel_requested = true;
  j.control->cancel =
      true;  // the engine stops at the next slice boundary; finish() stops the series
  return j.status;
}

ScanStatus ScanService::cancel_queued(Job& j, const std::string& reason) {
  queue_.erase(std::remove(queue_.begin(), queue_.end(), j.status.id), queue_.end());
  j.status.state = JobState::Cancelled;
  j.status.reason = reason;
  j.status.finished_at = utc_timestamp_now();
  save_status(j);
  publish_state(j);
  j.events->close();
  const ScanStatus ended = j.status;
  retire(j);  // may evict j itself (a history of 0)
  return ended;
}

void ScanService::stop_rest_of_series(const ScanStatus& cancelled) {
  if (!cancelled.series) return;
  const auto& ids = cancelled.series->scans;
  for (std::size_t i = static_cast<std::size_t>(cancelled.series->index) + 1; i < ids.size(); ++i) {
    const auto it = jobs_.find(ids[i]);
    if (it == jobs_.end() || it->second->status.state != JobState::Queued) continue;
    cancel_queued(*it->second,
                  fmt::format("cancelled with the rest of series {}: scan {} was cancelled",
                              cancelled.series->name, cancelled.id));
    spdlog::info("scan {}: cancelled with its series", ids[i]);
  }
}

ScanStatus ScanService::pause(const std::string& id) {
  std::lock_guard lock(mutex_);
  Job& j = job(id);
  if (j.status.state != JobState::Running) {
    throw ApiError(409, fmt::format("scan {} is {}; only a running scan can be paused", id,
                                    to_string(j.status.state)));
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
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it != jobs_.end() && !is_terminal(it->second->status.state)) {
      const Job& j = *it->second;
      // Under the same lock events are published with, so nothing falls between the two.
      return {to_json(j.status), j.events, j.events->next_sequence()};
    }
  }
  // Ended: its full state from the state dir, then the stream is over.
  return {to_json(status(id)), closed_stream(), closed_stream()->next_sequence()};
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
  std::unique_lock lock(mutex_);
  std::vector<std::string> channels;
  JobState state = JobState::Done;
  if (const auto it = jobs_.find(id); it != jobs_.end()) {
    channels = it->second->status.channels;
    state = it->second->status.state;
  } else {
    lock.unlock();
    channels = status(id).channels;  // 404 for unknown ids
    lock.lock();
  }
  const std::string name = channel.empty() && !channels.empty() ? channels.front() : channel;
  if (std::find(channels.begin(), channels.end(), name) == channels.end()) {
    throw ApiError(404, fmt::format("scan {} has no channel '{}' (channels: {})", id, name,
                                    fmt::join(channels, ", ")));
  }
  const auto it = latest_frames_.find(name);
  if (frames_scan_ != id || it == latest_frames_.end()) {
    throw ApiError(
        404,
        state == JobState::Queued
            ? fmt::format("scan {} has not started yet", id)
            : fmt::format("no frame of channel '{}' in memory (frames are kept for the latest scan "
                          "only; the stack holds them all)",
                          name));
  }
  return it->second;
}

fs::path ScanService::scan_dir(const std::string& id) const {
  {
    std::lock_guard lock(mutex_);
    if (jobs_.count(id)) return store_.scan_dir(id);
  }
  // 404 for unknown ids before any path is formed; ids past the history are found on disk.
  if (!store_.has_scan(id)) throw ApiError(404, fmt::format("no scan with id '{}'", id));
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
  if (busy && frames_scan_ == running_id_) {
    for (const auto& [channel, frame] : latest_frames_) {
      out[0]["properties"]["last_z_readback_um"] = frame->meta.z_readback_um;
      break;
    }
  }
  return {{"instrument", instrument_name_},
          {"description", instrument_description_},
          {"profile", instrument_profile_},
          {"devices", out}};
}

ServiceCounters ScanService::counters(bool with_process_figures) const {
  std::lock_guard lock(mutex_);
  ServiceCounters c = totals_;
  for (JobState s : {JobState::Queued, JobState::Running, JobState::Done, JobState::Failed,
                     JobState::Cancelled}) {
    c.scans_by_state[s] = 0;
  }
  for (const auto& [id, job] : jobs_) ++c.scans_by_state[job->status.state];
  for (const auto& [state, n] : evicted_by_state_) c.scans_by_state[state] += n;
  c.queue_depth = static_cast<int>(queue_.size());
  c.scans_in_memory = static_cast<int>(jobs_.size());
  c.scans_evicted = evicted_;
  if (with_process_figures) process_figures(c);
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
    // The scan's frames, slabs and meshes were freed across a dozen threads'
    // malloc arenas; hand the free pages back, so a daemon that runs for months
    // stays at its working set instead of the sum of every arena's high water.
    ::malloc_trim(0);
  }
}

void ScanService::on_frame(Job& j, const FramePtr& frame) {
  std::lock_guard lock(mutex_);
  latest_frames_[frame->meta.channel] = frame;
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
                              {"waiting_for_level", j.status.waiting_for_level},
                              {"frames_done", j.status.frames_done},
                              {"frames_planned", j.status.frames_planned}});
}

void ScanService::run(Job& j) {
  {
    std::lock_guard lock(mutex_);
    latest_frames_.clear();  // previews of the latest scan only
    frames_scan_ = j.status.id;
    j.status.state = JobState::Running;
    j.status.started_at = utc_timestamp_now();
    save_status(j);
    publish_state(j);
  }
  spdlog::info("scan {} running", j.status.id);
  ScanOptions options;
  options.out_dir = store_.scan_dir(j.status.id);
  options.extra_sinks.push_back(
      {std::make_shared<FrameTapSink>([this, &j](const FramePtr& f) { on_frame(j, f); }),
       DeliveryPolicy::Lossless, 64});
  options.on_progress = [this, &j](const ScanProgress& p) {
    std::lock_guard lock(mutex_);
    j.status.scan_time_s = p.scan_time_s;
    j.status.eta_s = p.eta_s;
    j.status.live_volume_um3 = p.live_volume_um3;
    j.status.waiting_for_level = p.waiting_for_level;
  };
  std::string first_measured;  // the channel ScanProgress's live volume follows
  for (const auto& c : j.plan->channels) {
    if (c.measure && first_measured.empty()) {
      first_measured = c.name;
      // Known before the first frame, which a slice event may report before any progress.
      std::lock_guard lock(mutex_);
      j.status.waiting_for_level = !c.measure_settings.iso;
    }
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
      j.status.waiting_for_level = false;
    }
    summary["channel"] = channel;
    summary["coarse"] = coarse;
    j.events->publish("measurement", summary);
    if (!coarse) {
      // The live numbers end as the final ones, whatever the live thread sent last.
      nlohmann::json live = live_event_json(channel, r, j.plan->grid.slices);
      j.status.live[channel] = live;
      j.events->publish("live", std::move(live));
    }
  };
  options.on_live = [this, &j](const LiveMeasurement& live) {
    nlohmann::json data = live_event_json(live);
    std::lock_guard lock(mutex_);
    const auto it = j.status.live.find(live.channel);
    if (it != j.status.live.end() && it->value("final", false))
      return;  // it came after the final result
    j.status.live[live.channel] = data;
    j.events->publish("live", std::move(data));
  };
  try {
    if (options_.reopen_instrument) {
      // The old devices go before their context does, then the fresh instrument takes their place.
      instrument_.stage.reset();
      instrument_.detector.reset();
      instrument_.light_path.reset();
      // A plan that names its simulated specimen images that one, as `pinhole scan` does.
      instrument_ = j.plan->simulated_specimen ? open_instrument_for(*j.plan, default_registry())
                                               : options_.reopen_instrument();
    }
    {
      std::lock_guard lock(mutex_);
      j.status.truth = truth_json(instrument_);
      publish_state(j);
    }
    if (j.plan->time) {
      // A time-lapse: an event per point with every track's numbers.
      TimeLapseOptions series;
      series.scan = options;
      series.on_time_point = [this, &j](const nlohmann::json& point) {
        std::lock_guard lock(mutex_);
        j.events->publish("time_point", point);
      };
      const TimeLapseResult result = run_time_lapse(*j.plan, instrument_, series, *j.control);
      finish(j, result.state, result.reason, result.report);
    } else {
      const ScanResult result = run_scan(*j.plan, instrument_, options, *j.control);
      finish(j, result.outcome.state, result.outcome.reason, result.report);
    }
  } catch (const std::exception& e) {
    spdlog::error("scan {} failed: {}", j.status.id, e.what());
    finish(j, ScanState::Failed, e.what(), nlohmann::json::object());
  }
}

void ScanService::finish(Job& j, ScanState state, const std::string& reason,
                         const nlohmann::json& report) {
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
    // Not finished into a stack (no room for the z-ordered copy): the planes are in the partial
    // file.
    if (!s.partial_stack_file.empty()) s.partial_planes = scan.value("planes_written", 0);
  }
  if (state == ScanState::Failed && reason.rfind("sink ", 0) != 0) ++totals_.device_errors;
  save_status(j);
  if (s.state == JobState::Failed) j.events->publish("error", {{"message", s.reason}});
  publish_state(j);
  j.events->close();
  running_id_.clear();
  spdlog::info("scan {} {}{}{}", s.id, to_string(s.state), s.reason.empty() ? "" : ": ", s.reason);
  // A scan a client cancelled stops its series, as Ctrl-C stops `pinhole scan`'s;
  // a failed one does not, nor one the daemon's own stop cancelled.
  const ScanStatus ended = s;
  const bool stops_series = state == ScanState::Cancelled && j.cancel_requested;
  retire(j);  // it may evict j itself (a history of 0)
  if (stops_series) stop_rest_of_series(ended);
}

}  // namespace pinhole::acquisition::daemon
