// The shipped two-channel plans on the simulator: every measured layer and
// shell matched to its own compartment, and a chondron's derived volumes
// against the simulator's truth.
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using nlohmann::json;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

json scan(const std::string& plan_name, const pinhole::test::TempDir& dir) {
  const ScanPlan plan = load_plan(kConfig + "/scans/" + plan_name);
  Instrument instrument = open_instrument_for(plan, default_registry());
  ScanOptions options;
  options.out_dir = dir.path();
  ScanControl control;
  const ScanResult result = run_scan(plan, instrument, options, control);
  EXPECT_EQ(result.outcome.state, ScanState::Completed) << result.outcome.reason;
  return result.report;
}

// Object (channel, id) -> the truth it was matched to.
std::map<std::pair<std::string, int>, std::string> matched(const json& report) {
  std::map<std::pair<std::string, int>, std::string> out;
  for (const auto& e : report["error_pct"]) out[{e["channel"], e["object_id"]}] = e["truth"];
  return out;
}

TEST(CompartmentScan, LayeredBeadShellsEachMatchTheirOwnLayer) {
  pinhole::test::TempDir dir;
  const json r = scan("bead-layered-two-channel.yaml", dir);
  const auto m = matched(r);
  std::set<std::string> layers;
  for (const auto& [key, truth] : m) {
    EXPECT_TRUE(layers.insert(key.first + ":" + truth).second) << truth << " matched twice in " << key.first;
  }
  // Green (CMFDA) is layers 1, 3, 5; red (Texas Red) layers 2, 4 (config/specimens/bead-layered.yaml).
  for (const auto& [key, truth] : m) {
    const int k = truth.back() - '0';
    EXPECT_EQ(key.first == "green", k % 2 == 1) << key.first << " " << truth;
  }
  for (const char* want : {"green:bead-1/layer-5", "green:bead-1/layer-3", "red:bead-1/layer-4", "red:bead-1/layer-2"}) {
    EXPECT_TRUE(layers.count(want)) << want << "\n" << r["error_pct"].dump(1) << "\n" << r["unmatched"].dump(1);
  }
  // Seeded simulator, so these are the figures of this scan (shells within 2.6 %, the
  // 1.5 um core, smallest and most curved, -1.6 % in volume), with room.
  ASSERT_TRUE(r["error_pct"].is_array() && !r["error_pct"].empty()) << r.dump();
  for (const auto& e : r["error_pct"]) {
    const bool core = e["truth"] == "bead-1/layer-1";
    EXPECT_LT(std::abs(e["volume"].get<double>()), core ? 6.0 : 4.5) << e.dump();
    EXPECT_LT(std::abs(e["enclosed_volume"].get<double>()), core ? 6.0 : 4.5) << e.dump();
    EXPECT_LT(std::abs(e["area"].get<double>()), 4.5) << e.dump();
  }
  EXPECT_EQ(r["error_pct"].size() + r["unmatched"].size(), r["objects"].size());
}

TEST(CompartmentScan, ChondronCellCapsuleAndDerivedVolumes) {
  pinhole::test::TempDir dir;
  const json r = scan("chondron-two-channel.yaml", dir);
  const auto m = matched(r);
  ASSERT_TRUE(m.count({"green", 1})) << r["unmatched"].dump(1);
  ASSERT_TRUE(m.count({"red", 1})) << r["unmatched"].dump(1);
  EXPECT_EQ(m.at({"green", 1}), "chondron-1/cell");
  EXPECT_EQ(m.at({"red", 1}), "chondron-1/capsule");

  ASSERT_TRUE(r.contains("chondron"));
  const json& c = r["chondron"];
  EXPECT_EQ(c["cell_channel"], "green");
  EXPECT_EQ(c["capsule_channel"], "red");
  ASSERT_EQ(c["chondrons"].size(), 1u) << c.dump(1);
  const json& one = c["chondrons"][0];
  EXPECT_NEAR(one["pericellular_volume_um3"].get<double>(),
              one["total_volume_um3"].get<double>() - one["cell_volume_um3"].get<double>(), 1e-9);
  ASSERT_TRUE(one.contains("truth"));
  EXPECT_EQ(one["truth"]["object"], "chondron-1");
  // This scan: cell -0.7 %, total -1.0 %, pericellular -1.2 %.
  for (const char* q : {"cell", "total", "pericellular"}) {
    EXPECT_LT(std::abs(one["error_pct"][q].get<double>()), 3.0) << q << " " << one.dump(1);
  }
}

}  // namespace
