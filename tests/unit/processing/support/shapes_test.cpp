// The shape-family phantoms' analytic truth against the rendered solid: the
// partial-volume coverage, summed, is the volume; and the families' cases
// keep every object inside its own cell with room for the blur.

#include <gtest/gtest.h>

#include <numeric>

#include "support/family_cases.hpp"
#include "support/shapes.hpp"

namespace pinhole::processing::testing {
namespace {

double rendered_volume(const PhantomSpec& spec, const Body& body) {
  const Phantom ph = render(spec, body);
  const double sum = std::accumulate(ph.coverage.begin(), ph.coverage.end(), 0.0);
  return sum * spec.pixel_x_um * spec.pixel_y_um * spec.step_z_um;
}

PhantomSpec unblurred(int size) {
  PhantomSpec spec;
  spec.width = spec.height = spec.depth = size;
  spec.pixel_x_um = spec.pixel_y_um = spec.step_z_um = 0.2;
  spec.supersampling = 6;
  return spec;
}

TEST(Shapes, TorusVolumeIsTheRenderedOne) {
  Torus t;
  t.center_um = {6.1, 6.05, 6.02};
  t.ring_um = 3.5;
  t.tube_um = 1.3;
  std::mt19937_64 rng(3);
  t.rotation = random_rotation(rng);
  EXPECT_NEAR(rendered_volume(unblurred(61), t) / t.volume_um3(), 1, 2e-3);
  EXPECT_NEAR(t.area_um2(), 4 * std::numbers::pi * std::numbers::pi * 3.5 * 1.3, 1e-9);
}

TEST(Shapes, BallPairVolumeIsTheRenderedOne) {
  BallPair p;
  p.center_a_um = {4.0, 5.0, 5.0};
  p.center_b_um = {7.0, 5.5, 5.2};
  p.radius_a_um = 2.5;
  p.radius_b_um = 2.0;
  EXPECT_NEAR(rendered_volume(unblurred(56), p) / p.volume_um3(), 1, 2e-3);
  // Apart, the pair is two balls; one inside the other, the larger ball.
  BallPair apart = p;
  apart.center_b_um = {8.5 + 1e-9, 5.0, 5.0};
  EXPECT_NEAR(apart.volume_um3(), 4 * std::numbers::pi / 3 * (2.5 * 2.5 * 2.5 + 8.0), 1e-6);
  EXPECT_NEAR(apart.area_um2(), 4 * std::numbers::pi * (2.5 * 2.5 + 4.0), 1e-6);
  BallPair nested = p;
  nested.center_b_um = {4.5 - 1e-9, 5.0, 5.0};
  EXPECT_NEAR(nested.area_um2(), 4 * std::numbers::pi * 2.5 * 2.5, 1e-6);
}

TEST(Shapes, FamilyCasesKeepTheirObjectsInTheirCells) {
  for (Family f : {Family::Tori, Family::BallPairs, Family::Fields}) {
    for (int i = 0; i < 4; ++i) {
      const FamilyCase c = family_case(f, i, 0, 0);
      ASSERT_EQ(c.bodies.size(), c.truth.size());
      const double width_um = c.spec.width * c.spec.pixel_x_um;
      for (std::size_t k = 0; k < c.truth.size(); ++k) {
        const TruthObject& t = c.truth[k];
        EXPECT_GT(t.center_um[0], t.cell_x0_um);
        EXPECT_LT(t.center_um[0], t.cell_x1_um);
        EXPECT_LE(t.cell_x1_um, width_um);
        // The cell's edges are background: 1 um inside them, still outside.
        for (double y = 0; y < c.spec.height * c.spec.pixel_y_um; y += 0.1) {
          EXPECT_FALSE(c.bodies[k]->inside({t.cell_x0_um + 1.0, y, t.center_um[2]}));
          EXPECT_FALSE(c.bodies[k]->inside({t.cell_x1_um - 1.0, y, t.center_um[2]}));
        }
      }
    }
  }
}

}  // namespace
}  // namespace pinhole::processing::testing
