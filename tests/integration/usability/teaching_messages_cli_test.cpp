// Messages that teach, on the command line: a mesh file is named where it was
// written, by `pinhole measure --mesh` and by a scan whose plan keeps meshes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "quick_plan.hpp"

using nlohmann::json;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

TEST(TeachingMessagesCli, MeshOptionSaysWhereItWroteTheFile) {
  TempDir dir;
  const auto plan = QuickPlan{}.write(dir);
  const auto scan = pinhole("scan -q " + quote(plan) + " --out " + quote(dir.path()));
  ASSERT_EQ(scan.exit_code, 0) << scan.err;
  const fs::path stack = dir.path() / "quick.ome.tif";

  const fs::path mesh = dir.path() / "bead.ply";
  const auto text = pinhole("measure " + quote(stack) + " --mesh " + quote(mesh));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  ASSERT_TRUE(fs::exists(mesh));
  EXPECT_THAT(text.out, HasSubstr("mesh   " + fs::absolute(mesh).string() + " ("));
  EXPECT_THAT(text.out, HasSubstr(" triangles"));

  const fs::path stl = dir.path() / "bead.stl";
  const auto j =
      pinhole("measure --json " + quote(stack) + " --mesh " + quote(stl) + " --mesh-object 1");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const json report = json::parse(j.out);
  EXPECT_EQ(report["mesh"]["file"], fs::absolute(stl).string());
  EXPECT_EQ(report["mesh"]["object"], 1);
  EXPECT_GT(report["mesh"]["triangles"].get<int>(), 100);
}

TEST(TeachingMessagesCli, ScanKeepingMeshesListsTheirFiles) {
  TempDir dir;
  QuickPlan p;
  p.channel =
      "{name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8, pixel_dwell_us: "
      "4.0,\n"
      "     measure: {iso: auto, min_object_um3: 10, mesh: true}}";
  const auto scan = pinhole("scan -q " + quote(p.write(dir)) + " --out " + quote(dir.path()));
  ASSERT_EQ(scan.exit_code, 0) << scan.err;
  EXPECT_THAT(scan.out, HasSubstr("mesh   " + (dir.path() / "quick.red.ply").string()));
  EXPECT_THAT(scan.out, HasSubstr("mesh   " + (dir.path() / "quick.red.object-1.ply").string()));
}

}  // namespace
}  // namespace pinhole::test
