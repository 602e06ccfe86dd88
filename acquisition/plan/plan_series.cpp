#include "pinhole/acquisition/plan/plan_series.hpp"

#include <fmt/format.h>

#include <map>
#include <set>

#include "useq_sequence.hpp"

namespace pinhole::acquisition {

using drivers::ConfigNode;

namespace {

// Where a shared map sits, for the keys that exclude each other there.
enum class Scope { Top, Stack, Channel, Measure, Other };

Scope scope_of(Scope parent, const std::string& key) {
  if (parent == Scope::Top && key == "stack") return Scope::Stack;
  if (parent == Scope::Channel && key == "measure") return Scope::Measure;
  return Scope::Other;
}

bool has_any(const YAML::Node& map, std::initializer_list<const char*> keys) {
  for (const char* k : keys) {
    if (map[k].IsDefined()) return true;
  }
  return false;
}

// A shared key the entry overrides implicitly, because the entry gave one that excludes it.
bool excluded(const YAML::Node& entry, const std::string& key, Scope scope) {
  switch (scope) {
    case Scope::Top:
      return key == "name" || key == "scans";  // the file's own name; the list itself
    case Scope::Stack:
      if ((key == "start_um" || key == "stop_um" || key == "step_um") &&
          has_any(entry, {"centre_um", "range_um"})) {
        return true;
      }
      if ((key == "centre_um" || key == "range_um") &&
          has_any(entry, {"start_um", "stop_um", "step_um"})) {
        return true;
      }
      return (key == "slices" && has_any(entry, {"stop_um"})) ||
             (key == "stop_um" && has_any(entry, {"slices"}));
    case Scope::Channel:
      return (key == "exposure_us" && has_any(entry, {"pixel_dwell_us"})) ||
             (key == "pixel_dwell_us" && has_any(entry, {"exposure_us"}));
    case Scope::Measure:
      return key == "gaussian_sigma_um" && has_any(entry, {"prefilter"});
    case Scope::Other:
      return false;
  }
  return false;
}

void inherit_map(const ConfigNode& entry, const YAML::Node& shared, Scope scope);

// The entry's channels merged by name into the shared ones, in the shared order.
void inherit_channels(const ConfigNode& entry, const ConfigNode& entry_channels,
                      const YAML::Node& shared) {
  std::map<std::string, YAML::Node> shared_by_name;
  std::vector<std::string> order;
  for (std::size_t i = 0; i < shared.size(); ++i) {
    const YAML::Node c = shared[i];
    if (!c.IsMap() || !c["name"].IsDefined() || !c["name"].IsScalar())
      continue;  // parse_plan complains
    shared_by_name.emplace(c["name"].Scalar(), c);
    order.push_back(c["name"].Scalar());
  }
  std::map<std::string, YAML::Node> own;
  for (const ConfigNode& c : entry_channels.elements()) {
    const std::string name = c.string("name");
    if (!shared_by_name.count(name)) {
      std::string known;
      for (const auto& n : order) known += (known.empty() ? "" : ", ") + n;
      c.child("name").fail(
          fmt::format("names no shared channel (shared: {}); an entry's channels adjust the file's "
                      "channels by name",
                      known));
    }
    if (!own.emplace(name, c.yaml()).second)
      c.child("name").fail(fmt::format("repeats channel name '{}'", name));
    inherit_map(c, shared_by_name.at(name), Scope::Channel);
  }
  YAML::Node merged(YAML::NodeType::Sequence);
  for (const auto& name : order)
    merged.push_back(own.count(name) ? own.at(name) : shared_by_name.at(name));
  YAML::Node map = entry.yaml();  // a handle: assigning through it edits the entry in place
  map["channels"] = merged;
}

// Every key of `shared` the entry lacks is added to the entry (the value node
// itself, so its file position stays); maps present in both merge deeper.
void inherit_map(const ConfigNode& entry, const YAML::Node& shared, Scope scope) {
  if (!entry.is_map()) entry.fail("must be a mapping");
  YAML::Node into = entry.yaml();
  const YAML::Node& lookup = into;  // const access: operator[] must not insert empty members
  for (auto it = shared.begin(); it != shared.end(); ++it) {
    const YAML::Node key = it->first;
    const YAML::Node value = it->second;
    if (!key.IsScalar()) continue;  // the file's own check reports it
    const std::string k = key.Scalar();
    if (excluded(lookup, k, scope)) continue;
    const YAML::Node mine = lookup[k];
    if (!mine.IsDefined()) {
      into.force_insert(key, value);
    } else if (scope == Scope::Top && k == "channels" && value.IsSequence()) {
      inherit_channels(entry, entry.child("channels"), value);
    } else if (mine.IsMap() && value.IsMap()) {
      inherit_map(entry.child(k), value, scope_of(scope, k));
    }
    // Otherwise the entry's own value replaces the shared one.
  }
}

}  // namespace

bool is_plan_list(const ConfigNode& root) {
  return root.has("scans");
}

PlanSeries parse_plan_series(const ConfigNode& root) {
  if (is_useq_sequence(root)) return parse_plan_series(plan_of_useq_sequence(root));
  PlanSeries series;
  series.source = root.source();
  series.name = std::filesystem::path(root.source()).stem().string();
  if (!is_plan_list(root)) {
    series.scans.push_back(parse_plan(root));
    series.name = series.scans.front().name;
    return series;
  }
  series.is_list = true;
  // The keys of a plan, each a default for every entry, and the list.
  root.allow_only({"name", "description", "hardware", "dyes", "simulation", "stack", "detector",
                   "channels", "channel_order", "chondron", "time", "scans"});
  if (root.has("name")) series.name = root.string("name");
  const ConfigNode scans = root.child("scans");
  const std::vector<ConfigNode> entries = scans.elements();
  if (entries.empty()) scans.fail("must list at least one scan");
  std::set<std::string> names;
  for (const ConfigNode& entry : entries) {
    if (!entry.is_map()) entry.fail("must be a mapping (a scan: name and the keys it changes)");
    if (!entry.has("name"))
      entry.fail("needs a name (each scan writes NAME.ome.tif and NAME.report.json)");
    inherit_map(entry, root.yaml(), Scope::Top);
    ScanPlan plan = parse_plan(entry);
    if (!names.insert(plan.name).second) {
      entry.child("name").fail(
          fmt::format("repeats scan name '{}' (each scan needs its own output files)", plan.name));
    }
    series.scans.push_back(std::move(plan));
  }
  return series;
}

PlanSeries load_plan_series(const std::filesystem::path& path) {
  return parse_plan_series(ConfigNode::load_file(path));
}

}  // namespace pinhole::acquisition
