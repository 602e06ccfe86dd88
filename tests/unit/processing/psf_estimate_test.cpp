// The PSF estimate (processing/psf/): against phantoms of known blur, the
// curvature model against a numerically blurred ball, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "pinhole/processing/psf_estimate.hpp"
#include "support/measure_phantom.hpp"
#include "support/phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::PhantomSpec;

PsfEstimate estimate(const testing::Phantom& ph) {
  std::vector<SliceView> views;
  for (int k = 0; k < ph.grid.depth; ++k) views.push_back(testing::view_of(ph, k));
  return estimate_psf(ph.grid, views, ph.z_um);
}

// A ball of radius r um, centred with a margin of 1.5 um plus the blur.
testing::Phantom ball(double r, double sxy, double sz, PhantomSpec spec = {}) {
  spec.psf_sigma_xy_um = sxy;
  spec.psf_sigma_z_um = sz;
  const double margin = 1.5 + 4 * sz;
  spec.width = spec.height = int(std::ceil(2 * (r + margin) / spec.pixel_x_um));
  spec.depth = int(std::ceil(2 * (r + margin) / spec.step_z_um));
  Ellipsoid e;
  e.center_um = {r + margin + 0.037, r + margin - 0.061, r + margin + 0.023};
  e.semi_axes_um = {r, r, r};
  return testing::render(spec, {e});
}

TEST(PsfEstimate, NoiseFreeBall) {
  const auto ph = ball(3.0, 0.106, 0.297);
  const PsfEstimate e = estimate(ph);
  std::printf("truth %.4f %.4f: %s\n", ph.blur_sigma_um[0], ph.blur_sigma_um[2],
              (std::ostringstream() << e).str().c_str());
  ASSERT_TRUE(e.estimable) << e.reason;
  EXPECT_NEAR(e.sigma_xy_um / ph.blur_sigma_um[0], 1, 0.03);
  EXPECT_NEAR(e.sigma_z_um / ph.blur_sigma_um[2], 1, 0.03);
}

}  // namespace
}  // namespace pinhole::processing
