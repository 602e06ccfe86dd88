// `pinhole reproduce --quick --out DIR` end to end: the report's findings
// read back from the CSVs it writes (midpoint vertices give more volume than
// the exact intersection, the median cuts the area error, the threshold
// matters, the dividing cubes' area does not converge), the default pipeline
// within 0.5 % volume and 1 % area on the same data, the plots and the
// report written; bad input refused with exit 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "run_command.hpp"
#include "temp_file.hpp"

using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kPinhole = PINHOLE_BIN;

// A CSV as rows of named cells (no quoted commas in the columns read here).
struct Csv {
  std::vector<std::map<std::string, std::string>> rows;
  double number(std::size_t row, const std::string& column) const {
    return std::stod(rows.at(row).at(column));
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      cells.push_back(cell), cell.clear();
    else
      cell += c;
  }
  cells.push_back(cell);
  return cells;
}

Csv read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  Csv csv;
  if (!std::getline(in, line)) return csv;
  const std::vector<std::string> header = split(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    csv.rows.push_back(row);
  }
  return csv;
}

class ReproduceCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new pinhole::test::TempDir();
    result_ = run_command(kPinhole + " reproduce --quick --out " + out().string());
  }
  static void TearDownTestSuite() { delete dir_; }
  void SetUp() override { ASSERT_EQ(result_.exit_code, 0) << result_.err << result_.out; }
  static std::filesystem::path out() { return dir_->path() / "reproduced"; }
  static Csv csv(const std::string& name) {
    const auto path = out() / (name + ".csv");
    EXPECT_TRUE(std::filesystem::exists(path)) << path;
    return read_csv(path);
  }
  // The cell of table `t` for a configuration and vertex placement.
  static double cell(const Csv& t, const std::string& configuration, const std::string& vertices,
                     const std::string& column) {
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      if (t.rows[i].at("configuration") == configuration && t.rows[i].at("vertices") == vertices)
        return t.number(i, column);
    }
    ADD_FAILURE() << "no cell " << configuration << " " << vertices;
    return NAN;
  }

  static pinhole::test::TempDir* dir_;
  static pinhole::test::CommandResult result_;
};
pinhole::test::TempDir* ReproduceCli::dir_ = nullptr;
pinhole::test::CommandResult ReproduceCli::result_;

const char* const kConfigurations[] = {"larger-volume", "smaller-volume"};

TEST_F(ReproduceCli, PrintsTheTablesAndTheProgress) {
  for (int t = 1; t <= 5; ++t)
    EXPECT_THAT(result_.out, HasSubstr("Table " + std::to_string(t) + ": Threshold"));
  EXPECT_THAT(result_.out, HasSubstr("1780.83 (+0.77)"));  // Table 1's first cell, the report's
  EXPECT_THAT(result_.err, HasSubstr("reproduce: step 1 of"));
  // The count it announces is the count it takes.
  const std::size_t of = result_.err.find(" of ", result_.err.find("step 1 of"));
  const std::string total = result_.err.substr(of + 4, result_.err.find(',', of) - of - 4);
  EXPECT_THAT(result_.err, HasSubstr("step " + total + " of " + total + ","));
  EXPECT_THAT(result_.err, HasSubstr("reproduce: done in"));
  EXPECT_THAT(result_.err, HasSubstr("table 3 of 5, measuring threshold 245"));
  const std::string report = pinhole::test::read_text(out() / "report.md");
  EXPECT_THAT(
      report,
      HasSubstr("| using larger vol. config. | volume in um3 (error in %) | 1780.83 (+0.77) |"));
  for (const char* png : {"error-vs-threshold.png", "error-vs-voxel-size.png",
                          "dividing-cubes-area.png", "live-scan-volume.png"}) {
    const std::string bytes = pinhole::test::read_text(out() / png);
    ASSERT_GT(bytes.size(), 8000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
    EXPECT_THAT(report, HasSubstr(std::string("(") + png + ")"));
  }
}

TEST_F(ReproduceCli, MidpointGivesMoreVolumeThanExactIntersection) {
  for (int t = 1; t <= 5; ++t) {
    const Csv table = csv("table-" + std::to_string(t));
    ASSERT_EQ(table.rows.size(), 4u);
    for (const char* c : kConfigurations) {
      EXPECT_GT(cell(table, c, "midpoint", "volume_um3"), cell(table, c, "exact", "volume_um3"))
          << "table " << t << " " << c;
    }
  }
}

TEST_F(ReproduceCli, TheMedianCutsTheAreaErrorAndBarelyMovesTheVolume) {
  const Csv with = csv("table-2"), without = csv("table-3");
  for (const char* c : kConfigurations) {
    for (const char* v : {"exact", "midpoint"}) {
      const double area_with = cell(with, c, v, "area_error_pct"),
                   area_without = cell(without, c, v, "area_error_pct");
      EXPECT_LT(area_with + 5.0, area_without) << c << " " << v;
      EXPECT_NEAR(cell(with, c, v, "volume_error_pct"), cell(without, c, v, "volume_error_pct"),
                  2.0)
          << c << " " << v;
    }
  }
}

TEST_F(ReproduceCli, TheThresholdMatters) {
  // The report's own pairs of thresholds move the volume on both data sets.
  for (const auto& [a, b] : {std::pair<int, int>{1, 2}, {4, 5}}) {
    const double va =
        cell(csv("table-" + std::to_string(a)), "larger-volume", "exact", "volume_um3");
    const double vb =
        cell(csv("table-" + std::to_string(b)), "larger-volume", "exact", "volume_um3");
    EXPECT_GT(va, vb * 1.001) << "tables " << a << " and " << b;
  }
  // Over the sweep, the volume error spans several percent on every data set.
  const Csv sweep = csv("threshold-sweep");
  std::map<std::string, std::pair<double, double>> range;
  for (std::size_t i = 0; i < sweep.rows.size(); ++i) {
    const std::string key = sweep.rows[i].at("data_set") + sweep.rows[i].at("median");
    const double e = sweep.number(i, "volume_error_pct");
    auto [it, fresh] = range.try_emplace(key, e, e);
    it->second = {std::min(it->second.first, e), std::max(it->second.second, e)};
  }
  EXPECT_EQ(range.size(), 3u);
  for (const auto& [key, r] : range) EXPECT_GT(r.second - r.first, 3.0) << key;
}

TEST_F(ReproduceCli, DividingCubesAreaDoesNotConvergeAndDependsOnOrientation) {
  const Csv study = csv("dividing-cubes");
  std::map<std::string, std::vector<std::pair<double, double>>>
      by_orientation;  // (cube, area error)
  std::map<std::string, double> finest_volume;
  for (std::size_t i = 0; i < study.rows.size(); ++i) {
    if (study.rows[i].at("levels") == "marching-cubes") {
      EXPECT_LT(std::abs(study.number(i, "area_error_pct")), 1.0)
          << study.rows[i].at("orientation");
      continue;
    }
    by_orientation[study.rows[i].at("orientation")].push_back(
        {study.number(i, "min_cube_voxels"), study.number(i, "area_error_pct")});
    finest_volume[study.rows[i].at("orientation")] = study.number(i, "volume_error_pct");
  }
  ASSERT_GE(by_orientation.size(), 3u);
  double finest_lo = INFINITY, finest_hi = -INFINITY;
  for (auto& [name, points] : by_orientation) {
    ASSERT_GE(points.size(), 4u) << name;
    std::sort(points.begin(), points.end());  // finest cube first
    for (const auto& [cube, error] : points) EXPECT_GT(error, 20.0) << name << " cube " << cube;
    // From the coarsest cube to one eight times smaller the error stays put.
    EXPECT_NEAR(points.front().second, points.back().second, 5.0) << name;
    finest_lo = std::min(finest_lo, points.front().second),
    finest_hi = std::max(finest_hi, points.front().second);
    EXPECT_LT(std::abs(finest_volume[name]), 2.0) << name;  // its volume does converge
  }
  EXPECT_GT(finest_hi - finest_lo, 3.0);
}

TEST_F(ReproduceCli, DefaultPipelineWithinHalfAPercentVolumeAndOnePercentArea) {
  // Every data set: the bright one (the report's thresholds near half its
  // unclipped signal) clips most of the bead, and the measurer reads its
  // contrast from the rims below the clip.
  const Csv d = csv("default-pipeline");
  ASSERT_EQ(d.rows.size(), 3u);
  for (std::size_t i = 0; i < d.rows.size(); ++i) {
    const std::string name = d.rows[i].at("data_set");
    if (name == "bright-70") {
      EXPECT_GT(d.number(i, "clipped_pct"), 50.0);
    } else {
      EXPECT_LE(d.number(i, "clipped_pct"), 50.0) << name;
    }
    EXPECT_LE(std::abs(d.number(i, "volume_error_pct")), 0.5) << name;
    EXPECT_LE(std::abs(d.number(i, "area_error_pct")), 1.0) << name;
  }
  const Csv findings = csv("findings");
  for (std::size_t i = 0; i < findings.rows.size(); ++i)
    EXPECT_EQ(findings.rows[i].at("holds"), "1");
}

TEST(ReproduceCliInput, RefusesAnOutThatCannotBeWrittenAndUnknownOptions) {
  pinhole::test::TempDir dir;
  const auto file = dir.path() / "a-file";
  std::ofstream(file) << "x\n";
  const auto r = run_command(kPinhole + " reproduce --quick --out " + (file / "below").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("pinhole reproduce: --out " + (file / "below").string() +
                               ": cannot create it"));
  const auto u = run_command(kPinhole + " reproduce --out " + dir.path().string() + " --fast");
  EXPECT_EQ(u.exit_code, 2);
  EXPECT_THAT(u.err, HasSubstr("--fast"));
  const auto c = run_command(kPinhole + " reproduce --out " + dir.path().string() + " --config " +
                             dir.path().string());
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_THAT(c.err, HasSubstr("--config " + dir.path().string() + ": no dyes.yaml"));
}

}  // namespace
