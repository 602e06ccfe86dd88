// The example specimens load, their truth is right, and bad files fail with
// file:line:col messages naming the key.

#include <cmath>

#include <gtest/gtest.h>

#include "pinhole/sim/specimen.hpp"
#include "pinhole/sim/truth.hpp"
#include "test_profile.hpp"

namespace pinhole::sim {
namespace {

using testing::repo_path;

const drivers::DyeLibrary& dyes() {
  static const drivers::DyeLibrary library = drivers::DyeLibrary::load(repo_path("config/dyes.yaml"));
  return library;
}

Specimen load(const std::string& file, std::uint64_t seed = 1998) {
  return load_specimen(drivers::ConfigNode::load_file(repo_path("config/specimens/" + file)), dyes(), seed);
}

const TruthRecord& find(const std::vector<TruthRecord>& truth, const std::string& object,
                        const std::string& compartment, const std::string& dye) {
  for (const auto& t : truth) {
    if (t.object == object && t.compartment == compartment && t.dye == dye) return t;
  }
  throw std::runtime_error("no truth record " + object + "/" + compartment + "/" + dye);
}

TEST(Specimens, LayeredBeadHasAlternatingLayersWithExactShellTruth) {
  const auto truth = specimen_truth(load("bead-layered.yaml"));
  const double r[6] = {0, 1.5, 3.0, 4.5, 6.0, 7.5};  // core radius 1.5, then 1.5 µm layers
  for (int k = 1; k <= 5; ++k) {
    const auto& t = find(truth, "bead-1", "layer-" + std::to_string(k), k % 2 ? "CMFDA" : "Texas Red");
    EXPECT_NEAR(t.volume_um3, 4.0 / 3.0 * M_PI * (std::pow(r[k], 3) - std::pow(r[k - 1], 3)), 1e-9);
    EXPECT_NEAR(t.area_um2, 4.0 * M_PI * (r[k] * r[k] + r[k - 1] * r[k - 1]), 1e-9);
  }
  EXPECT_NEAR(find(truth, "bead-1", "whole", "").volume_um3, 1767.1459, 1e-3);
}

TEST(Specimens, ChondronTruthGivesCellPericellularAndTotalVolume) {
  const auto truth = specimen_truth(load("chondron.yaml"));
  const auto& cell = find(truth, "chondron-1", "cell", "CMFDA");
  const auto& capsule = find(truth, "chondron-1", "capsule", "Texas Red");
  const auto& total = find(truth, "chondron-1", "chondron", "");
  EXPECT_NEAR(cell.volume_um3, 4.0 / 3.0 * M_PI * 6.0 * 4.5 * 3.5, 1e-6);
  EXPECT_NEAR(cell.volume_um3 + capsule.volume_um3, total.volume_um3, 1e-6);
  // Irregular capsule: total differs from the plain (a+t)(b+t)(c+t) ellipsoid, but not by much.
  const double plain = 4.0 / 3.0 * M_PI * 7.5 * 6.0 * 5.0;
  EXPECT_NE(total.volume_um3, plain);
  EXPECT_NEAR(total.volume_um3 / plain, 1.0, 0.15);
  EXPECT_GT(capsule.area_um2, total.area_um2);  // the shell has both surfaces
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(cell.centroid_um[i], i == 2 ? 9.2 : 49.8, 1e-9);
}

TEST(Specimens, SeededPlacementIsReproducibleAndNeverOverlaps) {
  const Specimen a = load("ellipsoids.yaml", 5), b = load("ellipsoids.yaml", 5), c = load("ellipsoids.yaml", 6);
  ASSERT_EQ(a.objects.size(), 8u);
  EXPECT_EQ(a.objects[3].surfaces[0].centre_um, b.objects[3].surfaces[0].centre_um);
  EXPECT_NE(a.objects[3].surfaces[0].centre_um, c.objects[3].surfaces[0].centre_um);
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    for (std::size_t j = i + 1; j < a.objects.size(); ++j) {
      const auto& si = a.objects[i].surfaces[0];
      const auto& sj = a.objects[j].surfaces[0];
      EXPECT_GE(norm(si.centre_um - sj.centre_um), si.max_extent_um() + sj.max_extent_um());
    }
  }
}

TEST(Specimens, BeadDiameterSpreadIsAPerBeadDraw) {
  const std::string text = R"(name: beads
objects:
  - type: bead
    count: 40
    region_um: {min: [0, 0, 0], max: [400, 400, 400]}
    diameter_um: 15
    diameter_sd_pct: 3
    dyes: [CMFDA]
)";
  const Specimen s = load_specimen(drivers::ConfigNode::parse(text, "beads.yaml"), dyes(), 3);
  double sum = 0, sum2 = 0;
  for (const auto& o : s.objects) {
    const double d = 2 * o.surfaces[0].semi_axes_um[0];
    sum += d;
    sum2 += d * d;
  }
  const double mean = sum / 40, sd = std::sqrt(sum2 / 40 - mean * mean);
  EXPECT_NEAR(mean, 15.0, 0.3);
  EXPECT_NEAR(sd / 15.0, 0.03, 0.012);
}

void expect_error(const std::string& text, const std::string& message) {
  try {
    load_specimen(drivers::ConfigNode::parse(text, "bad.yaml"), dyes(), 1);
    FAIL() << "no error for: " << message;
  } catch (const drivers::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(Specimens, BadFilesNameFileLineColumnAndKey) {
  expect_error("name: x\nobjects:\n  - type: bead\n    centre_um: [0, 0, 0]\n    diameter_um: 15\n    dyes: [Fluorescent Blue]\n",
               "bad.yaml:6:12: objects[0].dyes[0] names unknown dye 'Fluorescent Blue' (known: Alexa 488, "
               "Alexa 568, CMFDA, Cy5, DAPI, FITC, Texas Red)");
  expect_error("name: x\nobjects:\n  - type: bead\n    centre_um: [0, 0, 0]\n    diameter_um: -2\n    dyes: [CMFDA]\n",
               "bad.yaml:5:18: objects[0].diameter_um must be between 0.005 and 1000 (got -2)");
  expect_error("name: x\nobjects:\n  - type: cube\n",
               "bad.yaml:3:11: objects[0].type must be one of bead, ellipsoid, chondron (got 'cube')");
  expect_error("name: x\nobjects:\n  - type: ellipsoid\n    centre_um: [0, 0, 0]\n    semi_axes: [1, 2, 3]\n",
               "bad.yaml:5:5: objects[0].semi_axes is not a known key (expected one of: type, name, count, "
               "centre_um, region_um, margin_um, orientation_deg, semi_axes_um, semi_axes_sd_pct, "
               "irregularity, dyes, concentration)");
  expect_error("name: x\nobjects:\n  - type: bead\n    centre_um: [0, 0]\n    diameter_um: 2\n    dyes: [CMFDA]\n",
               "bad.yaml:4:16: objects[0].centre_um must be a list of 3 numbers (got 2)");
  expect_error("name: x\nobjects:\n  - type: bead\n    count: 2\n    region_um: {min: [0, 0, 0], max: [1, 1, 1]}\n    diameter_um: 8\n    dyes: [CMFDA]\n",
               "bad.yaml:5:16: objects[0].region_um has no room for bead-2 without overlap (margin 1 µm); "
               "enlarge the region or lower count");
}

}  // namespace
}  // namespace pinhole::sim
