#pragma once
// GET /api/v1/scans: which page of the daemon's history a request asks for,
// and the summary each listed scan is shown as.
//
//   ?state=S       only scans in state S (queued, running, done, failed, cancelled)
//   ?limit=N       at most N scans (1 to kMaxListLimit; default kDefaultListLimit)
//   ?after=ID      the scans after ID in the listing order (ID itself need not exist)
//   ?order=asc     submission order, oldest first (the default); desc: newest first
//
// Anything else, a repeated parameter or a bad value is refused (ApiError 400).

#include <cstddef>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "pinhole/acquisition/daemon/scan_status.hpp"

namespace pinhole::acquisition::daemon {

inline constexpr std::size_t kDefaultListLimit = 100;
inline constexpr std::size_t kMaxListLimit = 1000;

struct ListQuery {
  std::optional<JobState> state;
  std::size_t limit = kDefaultListLimit;
  std::optional<int> after;   // the cursor's sequence number
  bool newest_first = false;

  // The query string of this page with `after` replaced by `next_after`.
  std::string next_path(const std::string& next_after) const;
};

// The request's query parameters, decoded, a name as often as it was given.
ListQuery parse_list_query(const std::multimap<std::string, std::string>& params);

// A scan as a list shows it: the status without `measurements`, `counters` and
// `notes` (GET /scans/{id} has those).
nlohmann::json summary_json(const ScanStatus& status);

// The status with the parts summary_json leaves out cleared, as the daemon
// keeps ended scans in memory (their status.json holds the rest).
ScanStatus summary_of(const ScanStatus& status);

}  // namespace pinhole::acquisition::daemon
