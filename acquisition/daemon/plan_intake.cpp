#include "pinhole/acquisition/daemon/plan_intake.hpp"

#include <fmt/format.h>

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

ScanPlan parse_submitted_plan(const std::string& text, const std::string& source,
                              const PlanIntakePolicy& policy) {
  const drivers::ConfigNode root = drivers::ConfigNode::parse(text, source).relative_to(policy.plan_dir);

  const drivers::ConfigNode hardware = root.child("hardware");
  const fs::path named = root.resolve_path(hardware.as_string());
  if (canonical_or_normal(named) != canonical_or_normal(policy.hardware_profile)) {
    hardware.fail(fmt::format("names {} (from {}), but this daemon drives {}; submit plans for its instrument",
                              named.string(), policy.plan_dir.string(), policy.hardware_profile.string()));
  }
  if (auto dyes = root.optional_child("dyes")) {
    const fs::path config_root = canonical_or_normal(policy.plan_dir).parent_path();
    if (!is_inside(root.resolve_path(dyes->as_string()), config_root)) {
      dyes->fail(fmt::format("must name a dye library inside {}", config_root.string()));
    }
  }
  ScanPlan plan = parse_plan(root);
  plan.hardware_profile = policy.hardware_profile;
  return plan;
}

}  // namespace pinhole::acquisition::daemon
