// The shipped time-lapse example, config/scans/chondrocyte-osmotic-timelapse.yaml,
// run whole through the pinhole binary (label slow): 20 minutes of the
// simulator's clock in under two minutes of wall time, every cell one track
// from the first point to the last, each track's volume within 1 % of the
// truth at every point, and the osmotic swelling and regulation seen.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "run_command.hpp"
#include "temp_file.hpp"
#include "time_lapse_plan.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;

TEST(TimeLapseExample, EveryCellIsOneTrackWithinOnePercentOfTruthAtEveryPoint) {
  TempDir dir;
  const auto out = dir.path() / "out";
  const auto start = std::chrono::steady_clock::now();
  const auto r =
      run_command(kPinhole + " scan -q " + kSource +
                  "/config/scans/chondrocyte-osmotic-timelapse.yaml --out " + out.string());
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_LT(wall_s, 120.0);
  const json report = json::parse(read_text(out / "chondrocyte-osmotic-timelapse.report.json"));
  ASSERT_EQ(report["points"].size(), 41u);
  EXPECT_NEAR(report["points"].back()["t_s"].get<double>(), 1200.0, 1e-6);
  ASSERT_EQ(report["tracks"].size(), 3u) << "one track per chondrocyte, none broken";
  std::set<std::string> cells;
  double worst = 0;
  for (const json& track : report["tracks"]) {
    SCOPED_TRACE(track["id"].dump());
    EXPECT_EQ(track["truth_objects_seen"], 1) << "the track followed one cell: no swap";
    cells.insert(track["truth_object"].get<std::string>());
    ASSERT_EQ(track["points"].size(), 41u);
    double first = 0, peak = 0, last = 0;
    for (const json& p : track["points"]) {
      SCOPED_TRACE(p["point"].dump());
      ASSERT_TRUE(p.contains("volume_um3")) << p.dump();
      EXPECT_FALSE(p["touches_border"].get<bool>());
      const double error = p["error_pct"]["volume"].get<double>();
      EXPECT_LT(std::abs(error), 1.0) << p.dump();
      worst = std::max(worst, std::abs(error));
      const double truth = p["truth"]["volume_um3"].get<double>();
      if (p["point"] == 1) first = truth;
      peak = std::max(peak, truth);
      last = truth;
    }
    // The truth itself: swelling towards +25 %, regulation back towards +5 %.
    EXPECT_GT(peak / first, 1.15);
    EXPECT_LT(last / first, peak / first - 0.03);
  }
  EXPECT_EQ(cells.size(), 3u) << "each cell has its own track";
  std::printf("worst volume error %.3f %% over 3 tracks x 41 points, wall %.1f s\n", worst, wall_s);
}

}  // namespace
}  // namespace pinhole::test
