// The report's segmentation methods through the pinhole binary: a scan whose
// plan names a local operator measures what `pinhole measure --local-operator`
// measures on the written stack, to the bit; `--method ellipse-fit` measures
// the quick bead against its truth; bad input is refused with one message and
// exit code 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "measure_options.hpp"
#include "run_command.hpp"
#include "scanned_plan.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;
constexpr double kBeadVolumeUm3 = 1767.15, kBeadAreaUm2 = 706.86;

// The quick bead plan (128 x 128 x 38, 0.5 um steps) with `local_operator: median:3`.
class LocalOperatorScan : public pinhole::test::ScannedPlanTest<LocalOperatorScan> {
 public:
  static constexpr const char* kPlan = "bead-quick";
  static constexpr const char* kMeasureKeys = "local_operator: median:3";
};

json measure_json(const std::string& options) {
  const auto r = run_command(kPinhole + " measure --json " + options);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json();
}

TEST_F(LocalOperatorScan, ReportNamesTheOperator) {
  EXPECT_EQ(report()["settings"]["local_operator"], "median:3");
  ASSERT_EQ(report()["objects"].size(), 1u);
}

TEST_F(LocalOperatorScan, MeasuringTheStackWithTheSameOperatorGivesTheLiveNumbers) {
  const json& live = report();
  const std::string options = pinhole::test::prefilter_and_blur_options(live["settings"]) +
                              " --min-object-um3 10 --local-operator median:3 " + stack();
  const json measured = measure_json(options);
  ASSERT_EQ(measured["objects"].size(), live["objects"].size());
  for (const char* key : {"volume_um3", "area_um2", "voxels"}) {
    EXPECT_EQ(measured["objects"][0][key], live["objects"][0][key]) << key;  // to the bit
  }
  EXPECT_EQ(measured["settings"]["iso"], live["settings"]["iso"]);
  EXPECT_EQ(measured["settings"]["local_operator"], "median:3");
  // Without the operator the same stack measures otherwise: it was applied.
  const json raw = measure_json(pinhole::test::prefilter_and_blur_options(live["settings"]) +
                                " --min-object-um3 10 " + stack());
  EXPECT_NE(raw["objects"][0]["area_um2"], live["objects"][0]["area_um2"]);
  EXPECT_TRUE(raw["settings"]["local_operator"].is_null());
}

TEST_F(LocalOperatorScan, EllipseFitMeasuresTheBead) {
  const double iso = report()["settings"]["iso"].get<double>();
  for (const char* combine : {"union", "intersection"}) {
    for (const char* spline : {"", " --spline"}) {
      const json r =
          measure_json("--method ellipse-fit --iso " + std::to_string(iso) + " --combine " +
                       combine + spline + " --min-object-um3 10 " + stack());
      ASSERT_EQ(r["objects"].size(), 1u) << combine << spline;
      EXPECT_EQ(r["settings"]["method"], "ellipse-fit");
      EXPECT_EQ(r["settings"]["ellipse_fit"]["combine"], combine);
      EXPECT_FALSE(r["settings"].contains("prefilter"));
      const double volume = r["objects"][0]["volume_um3"].get<double>();
      const double area = r["objects"][0]["area_um2"].get<double>();
      EXPECT_NEAR(volume / kBeadVolumeUm3, 1, 0.03) << combine << spline;
      EXPECT_NEAR(area / kBeadAreaUm2, 1, 0.06) << combine << spline;
    }
  }
  // The text output says which method it was.
  const auto text = run_command(kPinhole + " measure --method ellipse-fit --spline --iso " +
                                std::to_string(iso) + " " + stack());
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("ellipse fit (union, spline, 2x)"));
}

TEST_F(LocalOperatorScan, BadInputIsRefusedWithOneMessage) {
  struct Refused {
    std::string options, message;
  };
  const Refused refused[] = {
      {"--local-operator median:4",
       "--local-operator 'median:4': the size must be an odd number from 3 to 15"},
      {"--local-operator blur", "unknown local operator 'blur'"},
      {"--method ellipse-fit", "--method ellipse-fit needs --iso LEVEL"},
      {"--method ellipse-fit --iso 100,120", "--method ellipse-fit needs --iso LEVEL"},
      {"--method ellipse-fit --iso 100 --prefilter none",
       "--prefilter applies to the marching cubes"},
      {"--combine intersection --iso 100", "--combine applies only with --method ellipse-fit"},
      {"--spline", "--spline applies only with --method ellipse-fit"},
  };
  for (const Refused& r : refused) {
    const auto result = run_command(kPinhole + " measure " + r.options + " " + stack());
    EXPECT_EQ(result.exit_code, 2) << r.options;
    EXPECT_THAT(result.err, HasSubstr(r.message)) << r.options;
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  }
  EXPECT_EQ(
      run_command(kPinhole + " measure --method dividing-squares --iso 100 " + stack()).exit_code,
      2);
}

TEST_F(LocalOperatorScan, PlanWithABadOperatorIsRefusedAtItsLine) {
  std::string plan = scanned_->plan_text;
  plan.replace(plan.find("median:3"), 8, "median:8");
  const auto path = dir() / "bad.yaml";
  std::ofstream(path) << plan;
  const auto r = run_command(kPinhole + " validate " + path.string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_THAT(r.err, HasSubstr("channels[0].measure.local_operator"));
  EXPECT_THAT(r.err, HasSubstr("the size must be an odd number"));
  EXPECT_THAT(r.err, HasSubstr(path.string() + ":"));
}

TEST(PinholeMeasureHelp, ListsTheSegmentationOptions) {
  const auto r = run_command(kPinhole + " measure --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option :
       {"--local-operator", "--method", "--combine", "--spline", "--supersample"}) {
    EXPECT_THAT(r.out, HasSubstr(option));
  }
}

}  // namespace
