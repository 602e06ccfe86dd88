#pragma once
// The scan queue: accepts plans, runs them one at a time in submission order
// on its worker thread (the only thread that touches the devices), keeps each
// scan's status, events and latest frames, and persists state in the StateStore.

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
#include "pinhole/acquisition/daemon/scan_status.hpp"
#include "pinhole/acquisition/daemon/state_store.hpp"
#include "pinhole/acquisition/engine/engine.hpp"
#include "pinhole/acquisition/engine/instrument.hpp"

namespace pinhole::acquisition::daemon {

struct ServiceOptions {
  PlanIntakePolicy intake;
  std::size_t max_queued = 64;  // more waiting scans get 503
  // When set, the instrument is opened afresh before every scan (pinholed does
  // this for simulated instruments): each scan then sees the specimen
  // unbleached, the stage at home and the clock at zero, so the same plan
  // gives the same numbers however many scans came before it.
  std::function<Instrument()> reopen_instrument;
};

// Totals since the daemon started, for GET /api/v1/metrics.
struct ServiceCounters {
  std::map<JobState, int> scans_by_state;
  int queue_depth = 0;
  std::uint64_t scans_submitted = 0;
  std::uint64_t frames_acquired = 0;
  std::uint64_t frames_dropped = 0;     // by any sink, from finished scans' reports
  std::uint64_t sink_waits = 0;
  std::uint64_t grab_retries = 0;
  std::uint64_t device_errors = 0;      // scans the engine ended as failed
  int event_followers = 0;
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

  // Throws drivers::ConfigError for a bad plan, ApiError(503) when the queue is full.
  ScanStatus submit(const std::string& plan_text);
  std::vector<ScanStatus> list() const;
  // Throws ApiError(404) for an unknown id (ids are validated by the caller).
  ScanStatus status(const std::string& id) const;

  // Each returns the status afterwards; ApiError(404) or (409) when the scan is
  // unknown or in a state where the request means nothing.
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
  ServiceCounters counters() const;
  std::string instrument_name() const { return instrument_name_; }

 private:
  struct Job;
  Job& job(const std::string& id);
  const Job& job(const std::string& id) const;
  void recover();
  void work();
  void run(Job& job);
  void finish(Job& job, ScanState state, const std::string& reason, const nlohmann::json& report);
  void on_frame(Job& job, const FramePtr& frame);
  void publish_state(Job& job);

  Instrument& instrument_;
  const StateStore& store_;
  ServiceOptions options_;
  nlohmann::json device_snapshot_;
  // Copies, for the HTTP threads: the worker may reopen the instrument meanwhile.
  const std::string instrument_name_;
  const std::string instrument_description_;
  const std::string instrument_profile_;
  const double pixel_um_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::string, std::unique_ptr<Job>> jobs_;
  std::deque<std::string> queue_;
  std::string running_id_;
  int next_sequence_ = 1;
  bool stopping_ = false;
  bool finish_running_on_stop_ = false;
  ServiceCounters totals_;
  std::thread worker_;
};

}  // namespace pinhole::acquisition::daemon
