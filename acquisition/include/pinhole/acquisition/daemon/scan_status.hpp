#pragma once
// What the daemon knows about one scan: the answer to GET /api/v1/scans/{id},
// and (without the live parts) status.json in the scan's folder.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pinhole::acquisition::daemon {

enum class JobState { Queued, Running, Done, Failed, Cancelled };
std::string_view to_string(JobState state);
std::optional<JobState> parse_job_state(std::string_view text);
bool is_terminal(JobState state);

// The place of a scan in a series: one submission of a plan file with a
// `scans:` list, each entry its own scan (own id, stack and report).
struct SeriesMembership {
  std::string name;                // the file's name (or "series")
  int index = 0;                   // 0-based position in the series
  std::vector<std::string> scans;  // every scan of the series, in order
};

struct ScanStatus {
  std::string id;
  std::string plan_name;
  std::vector<std::string> channels;
  JobState state = JobState::Queued;
  bool paused = false;
  std::string reason;                                 // why it failed or was cancelled
  std::vector<std::string> notes;                     // e.g. how the plan's hardware key was taken
  std::string submitted_at, started_at, finished_at;  // ISO 8601 UTC, "" until then

  int frames_done = 0;
  int frames_planned = 0;
  int pass = 0;
  int passes = 1;
  double scan_time_s = 0.0;
  double eta_s = 0.0;
  double live_volume_um3 = 0.0;
  bool waiting_for_level = false;  // the live volume's auto iso has no level yet
  // channel -> {"coarse": {...}, "final": {...}}, each {iso, slabs_measured, objects}.
  nlohmann::json measurements = nlohmann::json::object();
  // channel -> the newest `live` event's data (live_event.hpp), so a client
  // that connects mid-scan has every object's numbers at once.
  nlohmann::json live = nlohmann::json::object();
  // channel -> {dye, emission_nm}: what a display colours the channel's frames by.
  nlohmann::json dyes = nlohmann::json::object();
  // What a simulated instrument images ({object, compartment, dye, volume_um3,
  // area_um2}), known when the scan starts; empty for a real one.
  nlohmann::json truth = nlohmann::json::array();
  nlohmann::json counters = nlohmann::json::array();  // per sink, from the report

  // File names inside the scan's folder (its absolute path once the scan has
  // ended), "" when there is none.
  std::string folder;
  std::string stack_file;
  std::string report_file;
  std::string partial_stack_file;  // left by a scan the daemon did not see end
  int partial_planes = 0;          // planes a reader found in it

  std::optional<SeriesMembership> series;  // absent for a scan submitted on its own
};

nlohmann::json to_json(const ScanStatus& status);
// Throws nlohmann::json::exception or std::invalid_argument for a damaged file.
ScanStatus status_from_json(const nlohmann::json& j);

// Now, as 2024-05-01T12:00:00.123Z.
std::string utc_timestamp_now();

}  // namespace pinhole::acquisition::daemon
