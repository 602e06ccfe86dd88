// A plan's `measure: {method: dividing-cubes}`: what it accepts and refuses
// (file:line:col, the key), and a live single-pass scan measured with it, the
// same numbers as the saved stack measured afterwards.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/dividing_cubes.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using nlohmann::json;
using pinhole::drivers::ConfigError;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

// One pass of 40 slices; the measure section on line 15.
std::string plan_text(const std::string& measure, int passes = 1) {
  return "name: t\n"
         "hardware: " +
         kConfig +
         "/hardware/sim.yaml\n"
         "dyes: " +
         kConfig +
         "/dyes.yaml\n"
         "stack:\n"
         "  start_um: 0\n"
         "  step_um: 0.5\n"
         "  slices: 40\n"
         "  passes: " +
         std::to_string(passes) +
         "\n"
         "channels:\n"
         "  - name: red\n"
         "    dye: Texas Red\n"
         "    laser_power_pct: 20\n"
         "    gain: 700\n"
         "    pixel_dwell_us: 2\n"
         "    measure: " +
         measure + "\n";
}

std::string error_of(const std::string& text) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("plan.yaml", text);
  try {
    load_plan(file);
  } catch (const ConfigError& e) {
    return std::string(e.what()).substr(file.string().size());
  }
  return "no error";
}

TEST(DividingPlan, ReadsTheMethodAndItsSmallestCube) {
  pinhole::test::TempDir dir;
  const ScanPlan plan = load_plan(dir.write(
      "a.yaml",
      plan_text("{method: dividing-cubes, iso: 90, min_cube: 0.125, min_object_um3: 5}")));
  const auto& d = plan.channels[0].dividing_cubes;
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->iso, 90);
  EXPECT_EQ(d->levels, 3);
  EXPECT_EQ(d->min_object_um3, 5);
  EXPECT_EQ(plan.channels[0].measure_settings.prefilter, pinhole::processing::Prefilter::None);
  EXPECT_EQ(
      load_plan(dir.write("b.yaml", plan_text("{method: dividing-cubes, iso: 90, min_cube: 1/64}")))
          .channels[0]
          .dividing_cubes->levels,
      6);
  EXPECT_EQ(
      load_plan(dir.write("c.yaml", plan_text("{method: dividing-cubes, iso: 90, levels: 2}")))
          .channels[0]
          .dividing_cubes->levels,
      2);
  EXPECT_EQ(load_plan(dir.write("d.yaml", plan_text("{method: dividing-cubes, iso: 90}")))
                .channels[0]
                .dividing_cubes->levels,
            4);
  EXPECT_FALSE(load_plan(dir.write("e.yaml", plan_text("{method: marching-cubes, iso: 90}")))
                   .channels[0]
                   .dividing_cubes);
}

TEST(DividingPlan, RefusesWhatDoesNotApply) {
  EXPECT_THAT(
      error_of(plan_text("{method: dividing-cubes}")),
      HasSubstr(
          ":15:23: channels[0].measure.method dividing-cubes in a live scan needs a numeric iso"));
  EXPECT_THAT(
      error_of(plan_text("{method: dividing-cubes, iso: auto}")),
      HasSubstr("channels[0].measure.iso dividing-cubes in a live scan needs a numeric iso"));
  EXPECT_THAT(error_of(plan_text("{method: dividing-cubes, iso: 90, prefilter: gaussian-3d}")),
              HasSubstr("channels[0].measure.prefilter does not apply to method: dividing-cubes"));
  EXPECT_EQ(error_of(plan_text("{method: dividing-cubes, iso: 90, prefilter: none}")), "no error");
  EXPECT_THAT(error_of(plan_text("{method: dividing-cubes, iso: 90, vertices: exact}")),
              HasSubstr("channels[0].measure.vertices does not apply"));
  EXPECT_THAT(error_of(plan_text("{method: dividing-cubes, iso: 90, blur_correction: psf}")),
              HasSubstr("channels[0].measure.blur_correction does not apply"));
  EXPECT_THAT(error_of(plan_text("{method: dividing-cubes, iso: 90, mesh: true}")),
              HasSubstr("channels[0].measure.mesh does not apply"));
  EXPECT_THAT(error_of(plan_text("{method: dividing-cubes, iso: 90, threads: 2}")),
              HasSubstr("channels[0].measure.threads does not apply"));
  EXPECT_THAT(
      error_of(plan_text("{method: dividing-cubes, iso: 90, min_cube: 0.3}")),
      HasSubstr("channels[0].measure.min_cube must be 1, 1/2, 1/4, ... 1/64 of a voxel edge"));
  EXPECT_THAT(error_of(plan_text("{method: dividing-cubes, iso: 90, levels: 7}")),
              HasSubstr("channels[0].measure.levels must be between 0 and 6"));
  EXPECT_THAT(error_of(plan_text("{method: dividing-cubes, iso: 90, levels: 2, min_cube: 0.25}")),
              HasSubstr("not both"));
  EXPECT_THAT(error_of(plan_text("{iso: 90, levels: 2}")),
              HasSubstr("channels[0].measure.levels applies to method: dividing-cubes only"));
  EXPECT_THAT(error_of(plan_text("{method: octree}")),
              HasSubstr("channels[0].measure.method must be one of"));
  EXPECT_THAT(
      error_of(plan_text("{method: dividing-cubes, iso: 90}", 2)),
      HasSubstr("channels[0].measure.method dividing-cubes takes the slices in z order: it needs a "
                "single pass (the plan has 2)"));
}

TEST(DividingPlan, LiveScanMeasuresTheBeadAsTheSavedStackDoes) {
  pinhole::test::TempDir dir;
  ScanPlan plan = load_plan(kConfig + "/scans/bead-quick.yaml");
  ASSERT_EQ(plan.passes.count, 1);
  pinhole::processing::DividingCubesSettings settings;
  settings.iso = 100;
  settings.levels = 3;
  settings.min_object_um3 = 10;
  plan.channels[0].dividing_cubes = settings;
  plan.channels[0].measure_settings.iso = 100;
  plan.channels[0].measure_settings.prefilter = pinhole::processing::Prefilter::None;
  plan.channels[0].blur_from_instrument_psf = false;
  Instrument instrument = open_instrument_for(plan, default_registry());
  ScanOptions options;
  options.out_dir = dir.path();
  ScanControl control;
  const ScanResult result = run_scan(plan, instrument, options, control);
  ASSERT_EQ(result.outcome.state, ScanState::Completed) << result.outcome.reason;
  const json& r = result.report;
  EXPECT_EQ(r["settings"]["method"], "dividing-cubes");
  EXPECT_EQ(r["settings"]["min_cube_levels"], 3);
  ASSERT_EQ(r["objects"].size(), 1u) << r["objects"].dump(1);
  ASSERT_EQ(r["error_pct"].size(), 1u);
  EXPECT_LT(std::abs(r["error_pct"][0]["volume"].get<double>()), 2.0);
  EXPECT_NEAR(r["error_pct"][0]["area"].get<double>(), 50.0, 6.0);  // the exposed faces' bias

  // The saved stack, measured afterwards, gives the same bits.
  StackReader reader(result.stack_path);
  const StackInfo& info = reader.info();
  pinhole::processing::DividingCubesMeasurer m(
      {int(info.size_x), int(info.size_y), info.size_z, *info.voxel_um.x, *info.voxel_um.y},
      settings);
  for (int z = 0; z < info.size_z; ++z) {
    const auto plane = reader.read_plane(0, z);
    m.push(z, *info.plane_position_z_um(0, z),
           pinhole::processing::SliceView{int(plane.width), int(plane.height), 8,
                                          plane.pixels.data(), 0});
  }
  const auto again = m.result();
  ASSERT_EQ(again.objects.size(), 1u);
  EXPECT_EQ(again.objects[0].volume_um3, r["objects"][0]["volume_um3"].get<double>());
  EXPECT_EQ(again.objects[0].area_um2, r["objects"][0]["area_um2"].get<double>());
}

}  // namespace
