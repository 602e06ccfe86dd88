#include "pinhole/acquisition/daemon/scan_status.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <array>
#include <chrono>
#include <stdexcept>

namespace pinhole::acquisition::daemon {

namespace {
constexpr std::array<std::pair<JobState, std::string_view>, 5> kNames{{
    {JobState::Queued, "queued"},
    {JobState::Running, "running"},
    {JobState::Done, "done"},
    {JobState::Failed, "failed"},
    {JobState::Cancelled, "cancelled"},
}};
}  // namespace

std::string_view to_string(JobState state) {
  for (const auto& [s, name] : kNames) {
    if (s == state) return name;
  }
  return "unknown";
}

std::optional<JobState> parse_job_state(std::string_view text) {
  for (const auto& [s, name] : kNames) {
    if (name == text) return s;
  }
  return std::nullopt;
}

bool is_terminal(JobState state) {
  return state == JobState::Done || state == JobState::Failed || state == JobState::Cancelled;
}

nlohmann::json to_json(const ScanStatus& s) {
  return {{"id", s.id},
          {"plan", s.plan_name},
          {"channels", s.channels},
          {"state", to_string(s.state)},
          {"paused", s.paused},
          {"reason", s.reason},
          {"notes", s.notes},
          {"submitted_at", s.submitted_at},
          {"started_at", s.started_at},
          {"finished_at", s.finished_at},
          {"progress",
           {{"frames_done", s.frames_done},
            {"frames_planned", s.frames_planned},
            {"pass", s.pass},
            {"passes", s.passes},
            {"scan_time_s", s.scan_time_s},
            {"eta_s", s.eta_s},
            {"live_volume_um3", s.live_volume_um3},
            {"waiting_for_level", s.waiting_for_level}}},
          {"measurements", s.measurements},
          {"live", s.live},
          {"dyes", s.dyes},
          {"truth", s.truth},
          {"counters", s.counters},
          {"files",
           {{"folder", s.folder},
            {"stack", s.stack_file},
            {"report", s.report_file},
            {"partial_stack", s.partial_stack_file},
            {"partial_planes", s.partial_planes}}},
          {"series", s.series ? nlohmann::json{{"name", s.series->name},
                                               {"index", s.series->index},
                                               {"count", s.series->scans.size()},
                                               {"scans", s.series->scans}}
                              : nlohmann::json()}};
}

ScanStatus status_from_json(const nlohmann::json& j) {
  ScanStatus s;
  s.id = j.at("id").get<std::string>();
  s.plan_name = j.at("plan").get<std::string>();
  s.channels = j.at("channels").get<std::vector<std::string>>();
  const auto state = parse_job_state(j.at("state").get<std::string>());
  if (!state)
    throw std::invalid_argument(
        fmt::format("unknown state '{}'", j.at("state").get<std::string>()));
  s.state = *state;
  s.paused = j.value("paused", false);
  s.reason = j.value("reason", "");
  s.notes = j.value("notes", std::vector<std::string>{});
  s.submitted_at = j.value("submitted_at", "");
  s.started_at = j.value("started_at", "");
  s.finished_at = j.value("finished_at", "");
  const nlohmann::json& p = j.at("progress");
  s.frames_done = p.value("frames_done", 0);
  s.frames_planned = p.value("frames_planned", 0);
  s.pass = p.value("pass", 0);
  s.passes = p.value("passes", 1);
  s.scan_time_s = p.value("scan_time_s", 0.0);
  s.eta_s = p.value("eta_s", 0.0);
  s.live_volume_um3 = p.value("live_volume_um3", 0.0);
  s.waiting_for_level = p.value("waiting_for_level", false);
  s.measurements = j.value("measurements", nlohmann::json::object());
  s.live = j.value("live", nlohmann::json::object());
  s.dyes = j.value("dyes", nlohmann::json::object());
  s.truth = j.value("truth", nlohmann::json::array());
  s.counters = j.value("counters", nlohmann::json::array());
  const nlohmann::json& f = j.at("files");
  s.folder = f.value("folder", "");
  s.stack_file = f.value("stack", "");
  s.report_file = f.value("report", "");
  s.partial_stack_file = f.value("partial_stack", "");
  s.partial_planes = f.value("partial_planes", 0);
  if (const auto series = j.find("series"); series != j.end() && !series->is_null()) {
    SeriesMembership m;
    m.name = series->at("name").get<std::string>();
    m.index = series->at("index").get<int>();
    m.scans = series->at("scans").get<std::vector<std::string>>();
    if (m.index < 0 || m.index >= static_cast<int>(m.scans.size()) || m.scans[m.index] != s.id) {
      throw std::invalid_argument(fmt::format("series.index {} does not name this scan", m.index));
    }
    s.series = std::move(m);
  }
  return s;
}

std::string utc_timestamp_now() {
  const auto now = std::chrono::system_clock::now();
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  return fmt::format("{:%Y-%m-%dT%H:%M:%S}.{:03d}Z",
                     fmt::gmtime(std::chrono::system_clock::to_time_t(now)), ms);
}

}  // namespace pinhole::acquisition::daemon
