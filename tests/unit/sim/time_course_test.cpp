// A specimen that changes with the clock: the osmotic volume curve, cells and
// capsules posed at a time (truth against the scaled ellipsoids' volume),
// drift, the renderer of a time step, and a challenge that would cut the
// capsule refused.

#include <gtest/gtest.h>

#include <cmath>

#include "pinhole/sim/sim_world.hpp"
#include "pinhole/sim/specimen.hpp"
#include "pinhole/sim/truth.hpp"
#include "test_profile.hpp"

namespace pinhole::sim {
namespace {

using testing::repo_path;

const drivers::DyeLibrary& dyes() {
  static const drivers::DyeLibrary library =
      drivers::DyeLibrary::load(repo_path("config/dyes.yaml"));
  return library;
}

Specimen osmotic() {
  return load_specimen(
      drivers::ConfigNode::load_file(repo_path("config/specimens/chondrocytes-osmotic.yaml")),
      dyes(), 1998);
}

double truth_of(const std::vector<TruthRecord>& truth, const std::string& object,
                const std::string& compartment) {
  for (const auto& t : truth) {
    if (t.object == object && t.compartment == compartment) return t.volume_um3;
  }
  throw std::runtime_error("no truth for " + object + "/" + compartment);
}

TEST(TimeCourse, OsmoticCurveRisesThenRegulates) {
  OsmoticChallenge c;  // +25 %, 60 s, towards +5 %, 300 s
  c.at_s = 45;
  EXPECT_EQ(c.volume_factor(0), 1.0);
  EXPECT_EQ(c.volume_factor(45), 1.0);
  for (double s : {1.0, 30.0, 60.0, 240.0, 900.0}) {
    const double expected = 1 + (1 - std::exp(-s / 60)) * (0.05 + 0.20 * std::exp(-s / 300));
    EXPECT_NEAR(c.volume_factor(45 + s), expected, 1e-12) << s;
  }
  EXPECT_NEAR(c.volume_factor(45 + 1e5), 1.05, 1e-9);
  // The peak lies between the plateau it regulates to and the full swell.
  EXPECT_GT(c.peak_volume_factor(), 1.15);
  EXPECT_LT(c.peak_volume_factor(), 1.25);
}

TEST(TimeCourse, CellsFollowTheCurveAndEveryObjectDrifts) {
  const Specimen specimen = osmotic();
  ASSERT_EQ(specimen.objects.size(), 3u);
  ASSERT_TRUE(specimen.time_course.challenge);
  const OsmoticChallenge& c = *specimen.time_course.challenge;
  const auto before = specimen_truth(specimen);
  for (double t : {44.0, 200.0, 1200.0}) {
    const Specimen posed = posed_at(specimen, t);
    const auto truth = specimen_truth(posed);
    for (std::size_t k = 0; k < specimen.objects.size(); ++k) {
      const SpecimenObject& o = specimen.objects[k];
      // Scaled about its centre, an (irregular) ellipsoid's volume scales exactly with the factor.
      EXPECT_NEAR(truth_of(truth, o.name, "whole") / truth_of(before, o.name, "whole"),
                  c.volume_factor(t), 1e-9)
          << o.name << " at " << t;
      const Vec3 moved = posed.objects[k].surfaces[0].centre_um - o.surfaces[0].centre_um;
      EXPECT_NEAR(norm(moved), 0.004 * t, 1e-9);
      EXPECT_EQ(moved[2], 0.0);
    }
  }
  // Drift directions differ between objects.
  EXPECT_GT(norm(specimen.objects[0].drift_um_per_s - specimen.objects[1].drift_um_per_s), 1e-3);
}

TEST(TimeCourse, AChondronsCapsuleDeformsLessThanItsCellAndBeadsKeepTheirSize) {
  const auto root = drivers::ConfigNode::parse(R"(name: x
osmotic_challenge: {at_s: 10, swell_pct: 25, regulated_pct: 5, capsule_coupling: 0.3}
objects:
  - {type: chondron, centre_um: [20, 20, 10], orientation_deg: [25, 30, 10],
     cell: {semi_axes_um: [5, 4, 3], dye: CMFDA}, capsule: {thickness_um: 1.5, dye: Texas Red, irregularity: 0.05}}
  - {type: bead, centre_um: [50, 20, 10], diameter_um: 6, dyes: [Texas Red]}
)",
                                               "capsule.yaml");
  const Specimen specimen = load_specimen(root, dyes(), 3);
  const auto before = specimen_truth(specimen);
  const OsmoticChallenge& c = *specimen.time_course.challenge;
  for (double t : {5.0, 40.0, 120.0, 900.0}) {
    const auto truth = specimen_truth(posed_at(specimen, t));
    const double factor = c.volume_factor(t);
    EXPECT_NEAR(truth_of(truth, "chondron-1", "cell") / truth_of(before, "chondron-1", "cell"),
                factor, 1e-9)
        << t;
    EXPECT_NEAR(
        truth_of(truth, "chondron-1", "chondron") / truth_of(before, "chondron-1", "chondron"),
        1 + 0.3 * (factor - 1), 1e-6)
        << t;
    EXPECT_EQ(truth_of(truth, "bead-1", "whole"), truth_of(before, "bead-1", "whole"));
  }
}

TEST(TimeCourse, TheRendererIsThatOfTheTimeStep) {
  SimulationParams params;
  auto world = std::make_shared<SimWorld>(params, dyes(), osmotic(), FaultPlan{});
  const auto early = world->renderer_at(0.2);
  EXPECT_EQ(early.get(), world->renderer_at(0.9).get());
  const auto later = world->renderer_at(300.0);
  EXPECT_NE(early.get(), later.get());
  // The swollen cells give more signal in the cells' mid plane.
  drivers::LightPathSettings green;
  green.laser_line_nm = 488;
  green.laser_power_pct = 100;
  green.emission_min_nm = 500;
  green.emission_max_nm = 550;
  const drivers::Roi roi{192, 192, 256, 128};
  double sum_early = 0, sum_later = 0;
  for (float v : early->render(8.5, green, roi, 1.0, 10.0, {})) sum_early += v;
  for (float v : later->render(8.5, green, roi, 1.0, 10.0, {})) sum_later += v;
  EXPECT_GT(sum_later, 1.08 * sum_early);
  EXPECT_NEAR(truth_of(world->truth_at(300.0), "chondrocyte-a-1", "whole") /
                  truth_of(world->truth_at(0.0), "chondrocyte-a-1", "whole"),
              world->specimen().time_course.challenge->volume_factor(300.0), 1e-9);
}

void expect_same_truth(const std::vector<TruthRecord>& got, const std::vector<TruthRecord>& want,
                       const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].object, want[i].object) << what;
    EXPECT_EQ(got[i].compartment, want[i].compartment) << what;
    EXPECT_NEAR(got[i].volume_um3, want[i].volume_um3, 1e-10 * want[i].volume_um3) << what;
    EXPECT_NEAR(got[i].area_um2, want[i].area_um2, 1e-10 * want[i].area_um2) << what;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(got[i].centroid_um[k], want[i].centroid_um[k], 1e-9) << what << " axis " << k;
  }
}

TEST(TimeCourse, ThePosedTruthFromTheBaseSurfacesIsTheIntegratedOne) {
  // Irregular cells and capsules, turned, swollen and drifted over the whole curve.
  for (const char* file :
       {"config/specimens/chondrocytes-osmotic.yaml", "config/specimens/chondron.yaml"}) {
    Specimen specimen =
        load_specimen(drivers::ConfigNode::load_file(repo_path(file)), dyes(), 1998);
    if (!specimen.time_course.challenge) {
      specimen.time_course.challenge = OsmoticChallenge{};
      specimen.time_course.challenge->at_s = 10;
      for (SpecimenObject& o : specimen.objects) o.drift_um_per_s = {0.003, -0.002, 0.0};
    }
    const SpecimenSurfaceTruths base = surface_truths(specimen);
    for (double t : {0.0, 11.0, 45.0, 100.0, 333.0, 1200.0}) {
      const Specimen posed = posed_at(specimen, t);
      expect_same_truth(specimen_truth(posed, specimen, base), specimen_truth(posed),
                        std::string(file) + " at " + std::to_string(t));
    }
    // A surface changed other than by scale and move is integrated again, not scaled.
    Specimen reshaped = specimen;
    Surface& s = reshaped.objects.front().surfaces.back();
    s.semi_axes_um[0] *= 1.1;
    expect_same_truth(specimen_truth(reshaped, specimen, base), specimen_truth(reshaped),
                      std::string(file) + " reshaped");
  }
}

TEST(TimeCourse, ASwellThroughTheCapsuleIsRefusedAtTheChallenge) {
  const auto root = drivers::ConfigNode::parse(R"(name: x
osmotic_challenge: {at_s: 10, swell_pct: 90, regulated_pct: 80, capsule_coupling: 0}
objects:
  - {type: chondron, centre_um: [10, 10, 10], cell: {semi_axes_um: [4, 3, 3], dye: CMFDA},
     capsule: {thickness_um: 0.5, dye: Texas Red}}
)",
                                               "bad.yaml");
  try {
    load_specimen(root, dyes(), 1);
    FAIL() << "accepted";
  } catch (const drivers::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:2:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("through its capsule"), std::string::npos) << e.what();
  }
}

TEST(TimeCourse, AStaticSpecimenKeepsItsRendererAndTruth) {
  SimulationParams params;
  const auto specimen = load_specimen(
      drivers::ConfigNode::load_file(repo_path("config/specimens/chondron.yaml")), dyes(), 1998);
  auto world = std::make_shared<SimWorld>(params, dyes(), specimen, FaultPlan{});
  EXPECT_EQ(world->renderer_at(500.0).get(), &world->renderer());
  EXPECT_EQ(world->truth_at(500.0).front().volume_um3, world->truth().front().volume_um3);
}

}  // namespace
}  // namespace pinhole::sim
