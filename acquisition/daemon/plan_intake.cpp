#include "pinhole/acquisition/daemon/plan_intake.hpp"

#include <fmt/format.h>

#include "../plan/useq_sequence.hpp"
#include "pinhole/drivers/config_node.hpp"

namespace pinhole::acquisition::daemon {

namespace fs = std::filesystem;

namespace {
fs::path canonical_or_normal(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p), ec);
  return ec ? fs::absolute(p).lexically_normal() : c;
}

bool is_inside(const fs::path& path, const fs::path& folder) {
  const fs::path rel = canonical_or_normal(path).lexically_relative(canonical_or_normal(folder));
  return !rel.empty() && *rel.begin() != "..";
}
}  // namespace

PlanIntakePolicy PlanIntakePolicy::beside_profile(const fs::path& hardware_profile) {
  return {hardware_profile, canonical_or_normal(hardware_profile).parent_path().parent_path() / "scans"};
}

namespace {
// The keys that name files, checked before anything is opened. `hardware` is
// required of a single plan; in a list, the shared part or an entry gives it.
void check_file_keys(const drivers::ConfigNode& node, const PlanIntakePolicy& policy, bool hardware_required) {
  if (!node.is_map()) return;  // parse_plan says what is wrong
  if (hardware_required || node.has("hardware")) {
    const drivers::ConfigNode hardware = node.child("hardware");
    const fs::path named = node.resolve_path(hardware.as_string());
    if (canonical_or_normal(named) != canonical_or_normal(policy.hardware_profile)) {
      hardware.fail(fmt::format("names {} (from {}), but this daemon drives {}; submit plans for its instrument",
                                named.string(), policy.plan_dir.string(), policy.hardware_profile.string()));
    }
  }
  if (auto dyes = node.optional_child("dyes")) {
    const fs::path config_root = canonical_or_normal(policy.plan_dir).parent_path();
    if (!is_inside(node.resolve_path(dyes->as_string()), config_root)) {
      dyes->fail(fmt::format("must name a dye library inside {}", config_root.string()));
    }
  }
}

drivers::ConfigNode parse_root(const std::string& text, const std::string& source, const PlanIntakePolicy& policy) {
  const drivers::ConfigNode root = drivers::ConfigNode::parse(text, source).relative_to(policy.plan_dir);
  // A useq-schema sequence is the plan it describes, whose file keys are checked as any plan's.
  return is_useq_sequence(root) ? plan_of_useq_sequence(root) : root;
}

ScanPlan parse_single(const drivers::ConfigNode& root, const PlanIntakePolicy& policy) {
  check_file_keys(root, policy, true);
  ScanPlan plan = parse_plan(root);
  plan.hardware_profile = policy.hardware_profile;
  return plan;
}
}  // namespace

ScanPlan parse_submitted_plan(const std::string& text, const std::string& source,
                              const PlanIntakePolicy& policy) {
  const drivers::ConfigNode root = parse_root(text, source, policy);
  if (root.is_map() && is_plan_list(root)) {
    root.child("scans").fail("makes this a series of scans; submit it as one (parse_submitted_series)");
  }
  return parse_single(root, policy);
}

std::size_t submitted_scan_count(const std::string& text, const std::string& source) {
  const drivers::ConfigNode root = drivers::ConfigNode::parse(text, source);
  if (!root.is_map() || !is_plan_list(root)) return 1;
  const drivers::ConfigNode scans = root.child("scans");
  return scans.is_sequence() ? scans.yaml().size() : 1;
}

PlanSeries parse_submitted_series(const std::string& text, const std::string& source,
                                  const PlanIntakePolicy& policy) {
  const drivers::ConfigNode root = parse_root(text, source, policy);
  if (!root.is_map() || !is_plan_list(root)) {
    PlanSeries single;
    single.scans.push_back(parse_single(root, policy));
    single.name = single.scans.front().name;
    return single;
  }
  // Every file key, shared or an entry's own, before parse_plan_series opens any file.
  check_file_keys(root, policy, false);
  const drivers::ConfigNode scans = root.child("scans");
  if (scans.is_sequence()) {
    for (const drivers::ConfigNode& entry : scans.elements()) check_file_keys(entry, policy, false);
  }
  PlanSeries series = parse_plan_series(root);
  if (!root.has("name")) series.name = "series";  // not the source's name ("request body")
  for (ScanPlan& plan : series.scans) {
    // An entry without hardware anywhere was refused by parse_plan; what is left is the daemon's.
    if (canonical_or_normal(plan.hardware_profile) != canonical_or_normal(policy.hardware_profile)) {
      throw drivers::ConfigError(source, 0, 0, "hardware",
                                 fmt::format("{} is not this daemon's instrument", plan.hardware_profile.string()));
    }
    plan.hardware_profile = policy.hardware_profile;
  }
  return series;
}

}  // namespace pinhole::acquisition::daemon
