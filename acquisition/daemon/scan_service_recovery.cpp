// What the scan service does with its state dir at start: scans found running
// are recovered as `pinhole recover` would and marked failed, queued ones queue
// again, and what a crash left of a submission is removed.
#include <algorithm>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/acquisition/daemon/scan_id.hpp"
#include "pinhole/acquisition/daemon/scan_service.hpp"
#include "pinhole/acquisition/engine/scan_recovery.hpp"
#include "scan_files.hpp"
#include "scan_job.hpp"

namespace pinhole::acquisition::daemon {

namespace fs = std::filesystem;

namespace {

// A queued scan's plan again, from the text it was submitted with: for a
// member of a series, the series' entry at its index.
ScanPlan stored_plan(const std::string& text, const fs::path& file, const ScanStatus& status,
                     const PlanIntakePolicy& intake) {
  PlanSeries series = parse_submitted_series(text, file.string(), intake);
  const std::size_t index = status.series ? static_cast<std::size_t>(status.series->index) : 0;
  if (series.is_list != status.series.has_value() || index >= series.scans.size() ||
      series.scans[index].name != status.plan_name) {
    throw std::runtime_error(fmt::format("{} does not hold the plan '{}' this scan was queued with", file.string(),
                                         status.plan_name));
  }
  return std::move(series.scans[index]);
}

}  // namespace

void ScanService::recover() {
  std::lock_guard lock(mutex_);
  if (const int removed = store_.remove_unfinished_submissions()) {
    spdlog::warn("state dir: removed {} submission(s) a crash interrupted before they were queued", removed);
  }
  store_.for_each_scan([&](StoredScan&& stored) {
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
      for (const fs::path& partial : unfinished_scans_in(dir)) {
        try {
          const RecoveredScan r = recover_scan(partial);
          status.partial_planes += r.stack.planes_recovered;
          status.notes.push_back(
              r.stack.stack.path.empty()
                  ? fmt::format("no plane of {} was completely written", partial.filename().string())
              : r.stack.was_finished
                  ? fmt::format("{} was finished before pinholed stopped; its report was written afresh",
                                r.stack.stack.path.filename().string())
                  : fmt::format("recovered {} planes from {} into {}", r.stack.planes_recovered,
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
        job->plan = stored_plan(stored.plan_text, dir / "plan.yaml", status, options_.intake);
        job->plan->source = dir / "plan.yaml";
        queue_.push_back(status.id);
      } catch (const std::exception& e) {
        status.state = JobState::Failed;
        status.reason = fmt::format("queued plan no longer valid: {}", e.what());
      }
    }
    save_status(*job);
    Job& j = *(jobs_[job->status.id] = std::move(job));
    if (is_terminal(j.status.state)) retire(j);
  });
  remove_incomplete_series();
  if (!jobs_.empty() || evicted_ > 0) {
    spdlog::info("state dir: {} scans, {} queued, {} ended ones past the history of {} (on disk only)",
                 jobs_.size() + static_cast<std::size_t>(evicted_), queue_.size(), evicted_,
                 options_.history_limit);
  }
}

void ScanService::remove_incomplete_series() {
  // A series is queued whole or not at all: a crash between its folders leaves
  // members whose siblings never reached the disk, and it was never acknowledged.
  std::vector<std::string> dropped;
  for (const auto& [id, job] : jobs_) {
    const ScanStatus& s = job->status;
    if (s.state != JobState::Queued || !s.series) continue;
    for (const std::string& sibling : s.series->scans) {
      if (!store_.has_scan(sibling)) {
        dropped.push_back(id);
        break;
      }
    }
  }
  for (const std::string& id : dropped) {
    spdlog::warn("scan {}: its series was cut short by a crash while it was submitted; removed", id);
    queue_.erase(std::remove(queue_.begin(), queue_.end(), id), queue_.end());
    jobs_.erase(id);
    store_.remove_scan(id);
  }
}

}  // namespace pinhole::acquisition::daemon
