#pragma once
// The scan queue: accepts plans, runs them one at a time in submission order
// on its worker thread (the only thread that touches the devices), keeps each
// scan's status, events and latest frames, and persists state in the StateStore.
//
// Memory stays bounded however long the daemon runs: a queued or running scan
// is held in full (plan, status, events); once it ends only a summary stays
// (summary_of: no measurements, counters, notes or events; its status.json
// holds the whole), and only for the newest `history_limit` ended scans.
// Older ones leave memory and the listing, but their folders stay, and
// status(id), scan_dir(id) and subscribe(id) read them back from there.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "pinhole/acquisition/daemon/event_stream.hpp"
#include "pinhole/acquisition/daemon/plan_intake.hpp"
#include "pinhole/acquisition/daemon/scan_list.hpp"
#include "pinhole/acquisition/daemon/scan_status.hpp"
#include "pinhole/acquisition/daemon/state_store.hpp"
#include "pinhole/acquisition/engine/engine.hpp"
#include "pinhole/acquisition/engine/instrument.hpp"
#include "pinhole/acquisition/engine/instrument_traits.hpp"

namespace pinhole::acquisition::daemon {

struct ServiceOptions {
  PlanIntakePolicy intake;
  std::size_t max_queued = 64;  // more waiting scans get 503
  // Ended scans kept (as summaries) in memory and in GET /scans; older ones
  // are answered from the state dir by id only.
  std::size_t history_limit = 1000;
  // When set, the instrument is opened afresh before every scan (pinholed does
  // this for simulated instruments): each scan then sees the specimen
  // unbleached, the stage at home and the clock at zero, so the same plan
  // gives the same numbers however many scans came before it.
  std::function<Instrument()> reopen_instrument;
};

// Totals since the daemon started, for GET /api/v1/metrics.
struct ServiceCounters {
  std::map<JobState, int> scans_by_state;  // every scan of the state dir, listed or not
  int queue_depth = 0;
  std::uint64_t scans_submitted = 0;
  std::uint64_t frames_acquired = 0;
  std::uint64_t frames_dropped = 0;     // by any sink, from finished scans' reports
  std::uint64_t sink_waits = 0;
  std::uint64_t grab_retries = 0;
  std::uint64_t device_errors = 0;      // scans the engine ended as failed
  int event_followers = 0;
  int scans_in_memory = 0;   // queued, running, and the ended ones of the history
  int scans_evicted = 0;     // ended scans past history_limit, on disk only
  // The process, from /proc/self and mallinfo2 (0 where not available).
  std::uint64_t resident_bytes = 0;
  std::uint64_t heap_in_use_bytes = 0;
  int open_fds = 0;
  int threads = 0;
};

// What POST /api/v1/scans queued: one scan, or every scan of a series in order.
struct Submission {
  std::string series_name;  // the plan's name for a single scan
  bool is_series = false;   // the plan file had a `scans:` list
  std::vector<ScanStatus> scans;
};

// One page of GET /api/v1/scans.
struct ScanPage {
  std::vector<ScanStatus> scans;  // summaries (summary_of)
  std::size_t total = 0;          // scans of the listing that match the query's state
  std::string next_after;         // the cursor for the next page; "" on the last
  std::size_t evicted = 0;        // ended scans no longer listed (history_limit)
};

// What a follower of GET scans/{id}/events starts from.
struct Subscription {
  nlohmann::json snapshot;                // current status, sent first
  std::shared_ptr<const EventStream> events;
  std::uint64_t from = 0;                 // first event after the snapshot
};

class ScanService {
 public:
  ScanService(Instrument& instrument, const StateStore& store, ServiceOptions options);
  ~ScanService();
  ScanService(const ScanService&) = delete;
  ScanService& operator=(const ScanService&) = delete;

  // Reads the state dir (a scan found running is marked failed, its partial
  // stack listed; queued scans queue again) and starts the worker.
  void start();
  // The running scan stops at its next slice boundary, or runs to its end when
  // `finish_running`; queued scans stay queued on disk for the next start.
  void stop(bool finish_running);

  // A plan, or a plan file with a `scans:` list (a series: each entry its own
  // scan, queued together, in order, with consecutive ids). Throws
  // drivers::ConfigError for a bad plan (any entry), ApiError(503) when the
  // queue cannot take them all, ApiError(409) when the state dir's disk
  // cannot hold them all; nothing is queued then.
  Submission submit(const std::string& plan_text);
  ScanPage list(const ListQuery& query) const;
  // In full (an ended scan's from its status.json). Throws ApiError(404) for an
  // unknown id (ids are validated by the caller).
  ScanStatus status(const std::string& id) const;

  // Each returns the status afterwards; ApiError(404) or (409) when the scan is
  // unknown or in a state where the request means nothing. Cancelling a scan
  // of a series also cancels the series' scans that have not started.
  ScanStatus cancel(const std::string& id);
  ScanStatus pause(const std::string& id);
  ScanStatus resume(const std::string& id);

  Subscription subscribe(const std::string& id) const;
  void follower_joined();
  void follower_left();

  // The latest frame of `channel` ("" = the first channel); ApiError(404) when
  // there is none (yet, or no longer: frames are kept for the latest scan only).
  FramePtr latest_frame(const std::string& id, const std::string& channel) const;
  // The scan's folder, for the HTTP layer to serve files from.
  std::filesystem::path scan_dir(const std::string& id) const;

  nlohmann::json devices() const;
  // With `process_figures` false, the scans' counts only: none of the /proc
  // reads and heap walk the metrics need, for health checks.
  ServiceCounters counters(bool process_figures = true) const;
  std::string instrument_name() const { return instrument_name_; }

 private:
  struct Job;
  Job& job(const std::string& id);
  const Job& job(const std::string& id) const;
  // An ended scan's full status, from its folder; `summary` is what memory
  // holds of it (nullptr once evicted). Called without the lock.
  ScanStatus stored_status(const std::string& id, const std::optional<ScanStatus>& summary) const;
  void recover();
  // Under the lock: ApiError(503) when stopping or when `n` more scans do not fit the queue.
  void require_queue_room(std::size_t n) const;
  // Under the lock, at start: queued members of a series a crash cut short are removed.
  void remove_incomplete_series();
  void work();
  void run(Job& job);
  void finish(Job& job, ScanState state, const std::string& reason, const nlohmann::json& report);
  void on_frame(Job& job, const FramePtr& frame);
  void publish_state(Job& job);
  // Under the lock: the job ended; keep its summary only, then trim the history.
  void retire(Job& job);
  void trim_history();
  // Under the lock: a queued scan cancelled, retired; returns its status then.
  ScanStatus cancel_queued(Job& job, const std::string& reason);
  // Under the lock: the queued scans of `cancelled`'s series after it are cancelled.
  void stop_rest_of_series(const ScanStatus& cancelled);
  void save_status(Job& job);  // logs and notes a failure instead of throwing

  Instrument& instrument_;
  const StateStore& store_;
  ServiceOptions options_;
  nlohmann::json device_snapshot_;
  // Copies, for the HTTP threads: the worker may reopen the instrument meanwhile.
  const std::string instrument_name_;
  const std::string instrument_description_;
  const std::string instrument_profile_;
  const double pixel_um_;
  const InstrumentTraits traits_;  // what submitted plans are checked against

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::string, std::unique_ptr<Job>> jobs_;  // by id = submission order
  std::size_t ended_in_memory_ = 0;                   // jobs_ entries that are ended
  std::map<JobState, int> evicted_by_state_;
  int evicted_ = 0;
  std::deque<std::string> queue_;
  std::string running_id_;
  // The latest frame per channel, of the latest scan to run only.
  std::string frames_scan_;
  std::map<std::string, FramePtr> latest_frames_;
  int next_sequence_ = 1;
  bool stopping_ = false;
  bool finish_running_on_stop_ = false;
  ServiceCounters totals_;
  std::thread worker_;
};

}  // namespace pinhole::acquisition::daemon
