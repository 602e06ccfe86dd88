// Meshes end to end: a scan whose plan asks for them writes PLY files that
// VTK's readers open watertight with the report's numbers; `pinhole measure
// --mesh` writes PLY and STL; a threshold series comes from one pass.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "scanned_plan.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;

json vtk_view(const std::filesystem::path& mesh) {
  const auto r = run_command("/usr/bin/python3 " + kSource + "/tests/integration/inspect_mesh_with_vtk.py " +
                             mesh.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json();
}

bool have_vtk() { return run_command("/usr/bin/python3 -c 'import vtk'").exit_code == 0; }

// The quick bead plan with meshes switched on.
class MeshScan : public pinhole::test::ScannedPlanTest<MeshScan> {
 public:
  static constexpr const char* kPlan = "bead-quick";
  static constexpr const char* kMeasureKeys = "mesh: true";
};

TEST_F(MeshScan, ReportListsTheChannelAndObjectMeshes) {
  const json& meshes = report()["meshes"]["red"];
  ASSERT_EQ(meshes.size(), 2u) << meshes.dump();
  EXPECT_EQ(meshes[0]["object"], 0);
  EXPECT_EQ(meshes[0]["file"], "bead-quick.red.ply");
  EXPECT_EQ(meshes[1]["object"], 1);
  EXPECT_EQ(meshes[1]["file"], "bead-quick.red.object-1.ply");
  for (const auto& m : meshes) EXPECT_TRUE(std::filesystem::exists(dir() / m["file"].get<std::string>()));
}

TEST_F(MeshScan, VtkOpensTheObjectMeshWatertightWithTheReportsNumbers) {
  if (!have_vtk()) GTEST_SKIP() << "/usr/bin/python3 has no vtk (tools/install-deps.sh installs python3-vtk9)";
  const json v = vtk_view(dir() / "bead-quick.red.object-1.ply");
  const json& o = report()["objects"][0];
  EXPECT_GT(v["triangles"].get<int>(), 1000);
  EXPECT_EQ(v["open_or_nonmanifold_edges"], 0);
  // The mesh is the iso-surface before the blur-bias correction.
  const double surface_volume = o["volume_um3"].get<double>() - o["volume_correction_um3"].get<double>();
  const double surface_area = o["area_um2"].get<double>() - o["area_correction_um2"].get<double>();
  EXPECT_NEAR(v["volume"].get<double>(), surface_volume, 1e-4 * surface_volume);
  EXPECT_NEAR(v["area"].get<double>(), surface_area, 1e-4 * surface_area);
}

TEST_F(MeshScan, MeasureWritesPlyAndStlOfTheSameSurface) {
  if (!have_vtk()) GTEST_SKIP() << "/usr/bin/python3 has no vtk";
  const std::string stack = MeshScan::stack();
  const auto ply = dir() / "m.ply", stl = dir() / "m.stl";
  for (const auto& file : {ply, stl}) {
    const auto r = run_command(kPinhole + " measure --iso 140 --mesh " + file.string() + " " + stack);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const json a = vtk_view(ply), b = vtk_view(stl);
  EXPECT_EQ(a["open_or_nonmanifold_edges"], 0);
  EXPECT_EQ(a["triangles"], b["triangles"]);
  EXPECT_NEAR(a["volume"].get<double>(), b["volume"].get<double>(), 1e-6 * a["volume"].get<double>());
}

TEST_F(MeshScan, ThresholdSeriesFromOnePassMatchesSingleRuns) {
  const std::string stack = MeshScan::stack();
  const auto series = run_command(kPinhole + " measure --json --iso 110,140 " + stack);
  ASSERT_EQ(series.exit_code, 0) << series.err;
  const json s = json::parse(series.out)["iso_series"];
  ASSERT_EQ(s.size(), 2u);
  const auto single = run_command(kPinhole + " measure --json --iso 140 " + stack);
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_EQ(s[1]["iso"], 140.0);
  EXPECT_EQ(s[1]["objects"][0]["volume_um3"], json::parse(single.out)["objects"][0]["volume_um3"]);
  EXPECT_GT(s[0]["objects"][0]["volume_um3"].get<double>(), s[1]["objects"][0]["volume_um3"].get<double>());
  const auto table = run_command(kPinhole + " measure --iso 110,140 " + stack);
  EXPECT_THAT(table.out, HasSubstr("threshold series"));
}

TEST_F(MeshScan, BadMeshOptionsGiveOneMessageAndExitCode2) {
  const std::string stack = MeshScan::stack();
  const auto obj = run_command(kPinhole + " measure --mesh x.obj " + stack);
  EXPECT_EQ(obj.exit_code, 2);
  EXPECT_THAT(obj.err, HasSubstr("must end in .ply or .stl"));
  const auto missing = run_command(kPinhole + " measure --iso 140 --mesh " + (dir() / "o.ply").string() +
                                   " --mesh-object 7 " + stack);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("--mesh-object 7: no such object"));
  const auto alone = run_command(kPinhole + " measure --mesh-object 1 " + stack);
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_THAT(alone.err, HasSubstr("needs --mesh"));
  const auto series = run_command(kPinhole + " measure --iso 100,100 " + stack);
  EXPECT_EQ(series.exit_code, 2);
  EXPECT_THAT(series.err, HasSubstr("given twice"));
}

}  // namespace
