// Matching measured objects to ground truth by compartment: concentric layers
// and shells share one centre, so the volumes decide; each compartment goes to
// one object, and the rest say why they have none.
#include "pinhole/acquisition/report/truth_matching.hpp"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/dye.hpp"
#include "pinhole/sim/specimen.hpp"
#include "pinhole/sim/truth.hpp"

using namespace pinhole::acquisition;
using pinhole::processing::ObjectMeasurement;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

std::vector<pinhole::drivers::GroundTruth> truth_of(const std::string& specimen) {
  const auto dyes = pinhole::drivers::DyeLibrary::load(kConfig + "/dyes.yaml");
  const auto root = pinhole::drivers::ConfigNode::load_file(kConfig + "/specimens/" + specimen);
  return pinhole::sim::specimen_truth(pinhole::sim::load_specimen(root, dyes, 1998));
}

const TruthShape& shape(const std::vector<TruthShape>& shapes, const std::string& label, const std::string& dye) {
  for (const auto& s : shapes) {
    if (s.label() == label && s.record.dye == dye) return s;
  }
  throw std::runtime_error("no truth " + label);
}

double ball(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }
double sphere(double r) { return 4.0 * M_PI * r * r; }

// What the measurer reports for a compartment, scaled by `f` (a measurement error).
ObjectMeasurement seen(int id, const TruthShape& t, double f = 1.0) {
  ObjectMeasurement o;
  o.id = id;
  o.volume_um3 = t.record.volume_um3 * f;
  o.enclosed_volume_um3 = t.enclosed_volume_um3 * f;
  o.area_um2 = t.outer_area_um2 * f;
  o.centroid_um = t.record.centroid_um;
  const double r = std::cbrt(3 * o.enclosed_volume_um3 / (4 * M_PI));
  for (int i = 0; i < 3; ++i) {
    o.bbox_min_um[i] = o.centroid_um[i] - r;
    o.bbox_max_um[i] = o.centroid_um[i] + r;
  }
  return o;
}

TEST(TruthShapes, LayersAndCapsuleGetTheirOuterSurface) {
  // bead-layered.yaml: 15 um bead, 5 layers of 1.5 um: radii 1.5, 3, 4.5, 6, 7.5 from the core out.
  const auto shapes = truth_shapes(truth_of("bead-layered.yaml"));
  const double radii[] = {1.5, 3.0, 4.5, 6.0, 7.5};
  for (int k = 1; k <= 5; ++k) {
    const auto& s = shape(shapes, "bead-1/layer-" + std::to_string(k), k % 2 ? "CMFDA" : "Texas Red");
    EXPECT_NEAR(s.enclosed_volume_um3, ball(radii[k - 1]), 1e-9) << k;
    EXPECT_NEAR(s.outer_area_um2, sphere(radii[k - 1]), 1e-9) << k;
    EXPECT_EQ(s.shell, k > 1);
  }
  const auto chondron = truth_shapes(truth_of("chondron.yaml"));
  const auto& capsule = shape(chondron, "chondron-1/capsule", "Texas Red");
  const auto& total = shape(chondron, "chondron-1/chondron", "");
  const auto& cell = shape(chondron, "chondron-1/cell", "CMFDA");
  EXPECT_TRUE(capsule.shell);
  EXPECT_FALSE(cell.shell);
  EXPECT_NEAR(capsule.enclosed_volume_um3, total.record.volume_um3, 1e-6 * total.record.volume_um3);
  EXPECT_NEAR(capsule.outer_area_um2, total.record.area_um2, 1e-6 * total.record.area_um2);
  EXPECT_DOUBLE_EQ(cell.enclosed_volume_um3, cell.record.volume_um3);
}

TEST(TruthMatching, ConcentricLayersOfOneDyeGoToTheirOwnCompartments) {
  const auto shapes = truth_shapes(truth_of("bead-layered.yaml"));
  // The green channel sees layers 5, 3 and 1 (core) as three objects with one centre,
  // listed in another order than the truth, each a little off.
  const std::vector<ObjectMeasurement> objects{seen(1, shape(shapes, "bead-1/layer-3", "CMFDA"), 1.04),
                                               seen(2, shape(shapes, "bead-1/layer-1", "CMFDA"), 0.9),
                                               seen(3, shape(shapes, "bead-1/layer-5", "CMFDA"), 0.98)};
  const auto matches = match_channel("CMFDA", objects, shapes);
  ASSERT_EQ(matches.size(), 3u);
  const char* expected[] = {"bead-1/layer-3", "bead-1/layer-1", "bead-1/layer-5"};
  for (int i = 0; i < 3; ++i) {
    ASSERT_NE(matches[i].truth, nullptr) << matches[i].reason;
    EXPECT_EQ(matches[i].truth->label(), expected[i]);
    EXPECT_EQ(matches[i].truth->record.dye, "CMFDA");
    EXPECT_EQ(matches[i].object_id, i + 1);
  }
}

TEST(TruthMatching, ChondronCellAndCapsuleByDye) {
  const auto shapes = truth_shapes(truth_of("chondron.yaml"));
  const auto capsule = match_channel("Texas Red", {seen(1, shape(shapes, "chondron-1/capsule", "Texas Red"))}, shapes);
  const auto cell = match_channel("CMFDA", {seen(1, shape(shapes, "chondron-1/cell", "CMFDA"))}, shapes);
  ASSERT_NE(capsule[0].truth, nullptr);
  ASSERT_NE(cell[0].truth, nullptr);
  EXPECT_EQ(capsule[0].truth->label(), "chondron-1/capsule");
  EXPECT_EQ(cell[0].truth->label(), "chondron-1/cell");
}

TEST(TruthMatching, ObjectsWithoutAFittingCompartmentSayWhy) {
  const auto shapes = truth_shapes(truth_of("bead-layered.yaml"));
  const TruthShape& outer = shape(shapes, "bead-1/layer-5", "CMFDA");
  ObjectMeasurement speck = seen(2, outer, 1.0);
  speck.volume_um3 = speck.enclosed_volume_um3 = 12;
  for (int i = 0; i < 3; ++i) speck.bbox_min_um[i] = 90, speck.bbox_max_um[i] = 91, speck.centroid_um[i] = 90.5;
  ObjectMeasurement merged = seen(3, outer, 1.0);
  merged.volume_um3 *= 5;  // e.g. two layers and the gap fused at too low an iso
  merged.enclosed_volume_um3 *= 1.2;
  const ObjectMeasurement twin = seen(4, outer, 1.1);
  const auto matches = match_channel("CMFDA", {seen(1, outer, 1.01), speck, merged, twin}, shapes);
  ASSERT_NE(matches[0].truth, nullptr);
  EXPECT_EQ(matches[0].truth->label(), "bead-1/layer-5");
  EXPECT_EQ(matches[1].truth, nullptr);
  EXPECT_THAT(matches[1].reason, HasSubstr("no 'CMFDA' compartment has its centre inside this object"));
  EXPECT_EQ(matches[2].truth, nullptr);
  EXPECT_THAT(matches[2].reason, HasSubstr("within 3x of its volume"));
  EXPECT_EQ(matches[3].truth, nullptr) << "layer-5 went to the closer object 1";
  EXPECT_THAT(matches[3].reason, HasSubstr("matched another object better"));
  const auto no_dye = match_channel("Alexa 647", {seen(1, outer)}, shapes);
  EXPECT_EQ(no_dye[0].truth, nullptr);
  EXPECT_THAT(no_dye[0].reason, HasSubstr("the specimen has no 'Alexa 647' compartment"));
}

}  // namespace
