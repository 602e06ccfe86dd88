#include "pinhole/acquisition/daemon/scan_list.hpp"

#include <fmt/format.h>

#include <charconv>
#include <set>

#include "pinhole/acquisition/daemon/api_error.hpp"
#include "pinhole/acquisition/daemon/scan_id.hpp"

namespace pinhole::acquisition::daemon {

namespace {
const std::set<std::string> kKnown{"state", "limit", "after", "order"};
}  // namespace

ListQuery parse_list_query(const std::multimap<std::string, std::string>& params) {
  ListQuery q;
  for (const auto& [name, value] : params) {
    if (!kKnown.count(name)) {
      throw ApiError(
          400,
          fmt::format(
              "unknown query parameter '{}' (GET /api/v1/scans takes state, limit, after, order)",
              name));
    }
    if (params.count(name) > 1)
      throw ApiError(400, fmt::format("query parameter '{}' is given more than once", name));
    if (name == "state") {
      q.state = parse_job_state(value);
      if (!q.state)
        throw ApiError(400, "state must be one of queued, running, done, failed, cancelled");
    } else if (name == "limit") {
      std::size_t n = 0;
      const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
      if (ec != std::errc{} || end != value.data() + value.size() || n < 1 || n > kMaxListLimit) {
        throw ApiError(400, fmt::format("limit must be an integer from 1 to {} (got '{}')",
                                        kMaxListLimit, value));
      }
      q.limit = n;
    } else if (name == "after") {
      if (!is_valid_scan_id(value)) {
        throw ApiError(
            400,
            fmt::format("after must be a scan id, as in the last page's 'next' (got '{}')", value));
      }
      q.after = scan_id_sequence(value);
    } else if (name == "order") {
      if (value != "asc" && value != "desc") {
        throw ApiError(
            400, fmt::format("order must be asc (oldest first) or desc (newest first) (got '{}')",
                             value));
      }
      q.newest_first = value == "desc";
    }
  }
  return q;
}

std::string ListQuery::next_path(const std::string& next_after) const {
  std::string path = fmt::format("/api/v1/scans?limit={}", limit);
  if (state) path += fmt::format("&state={}", to_string(*state));
  if (newest_first) path += "&order=desc";
  return path + "&after=" + next_after;  // ids are [0-9a-z-]: nothing to escape
}

nlohmann::json summary_json(const ScanStatus& status) {
  nlohmann::json j = to_json(status);
  j.erase("measurements");
  j.erase("live");
  j.erase("counters");
  j.erase("notes");
  return j;
}

ScanStatus summary_of(const ScanStatus& status) {
  ScanStatus s = status;
  s.measurements = nlohmann::json::object();
  s.live = nlohmann::json::object();
  s.counters = nlohmann::json::array();
  s.notes.clear();
  s.notes.shrink_to_fit();
  return s;
}

}  // namespace pinhole::acquisition::daemon
