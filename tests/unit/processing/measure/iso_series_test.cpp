// Several iso levels from one pass: each equals its own run, bit for bit.

#include "pinhole/processing/iso_series.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::PhantomSpec;
using testing::view_of;

testing::Phantom two_beads() {
  PhantomSpec spec;
  spec.width = 40;
  spec.height = 36;
  spec.depth = 28;
  spec.psf_sigma_xy_um = 0.12;
  spec.psf_sigma_z_um = 0.3;
  spec.photons_at_plateau = 60;
  Ellipsoid a, b;
  a.center_um = {2.5, 2.6, 3.4};
  a.semi_axes_um = {1.6, 1.3, 1.5};
  b.center_um = {5.6, 4.4, 3.9};
  b.semi_axes_um = {1.1, 1.1, 1.1};
  return testing::render(spec, {a, b});
}

TEST(IsoSeries, EachLevelEqualsItsOwnRun) {
  const testing::Phantom ph = two_beads();
  MeasureSettings settings;
  settings.prefilter = Prefilter::Gaussian3D;
  const std::vector<double> levels{90, 130, 170};
  IsoSeriesMeasurer series(ph.grid, settings, levels);
  for (int k = ph.grid.depth - 1; k >= 0; --k) series.push(k, ph.z_um[k], view_of(ph, k));
  ASSERT_TRUE(series.complete());
  const std::vector<MeasurementResult> results = series.result();
  ASSERT_EQ(results.size(), levels.size());
  double previous_volume = 1e300;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    MeasureSettings single = settings;
    single.iso = levels[i];
    const MeasurementResult alone = testing::measure(ph, single);
    ASSERT_EQ(results[i].objects.size(), 2u) << levels[i];
    ASSERT_EQ(alone.objects.size(), results[i].objects.size());
    EXPECT_EQ(results[i].iso, levels[i]);
    for (std::size_t o = 0; o < alone.objects.size(); ++o) {
      EXPECT_EQ(std::memcmp(&alone.objects[o].volume_um3, &results[i].objects[o].volume_um3, sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&alone.objects[o].area_um2, &results[i].objects[o].area_um2, sizeof(double)), 0);
    }
    // A higher level cuts a smaller object out of the same blur.
    EXPECT_LT(results[i].objects[0].volume_um3, previous_volume);
    previous_volume = results[i].objects[0].volume_um3;
  }
}

TEST(IsoSeries, RefusesNoRepeatedOrNonFiniteLevels) {
  const testing::Phantom ph = two_beads();
  EXPECT_THROW(IsoSeriesMeasurer(ph.grid, {}, {}), std::invalid_argument);
  EXPECT_THROW(IsoSeriesMeasurer(ph.grid, {}, {100, 120, 100}), std::invalid_argument);
  EXPECT_THROW(IsoSeriesMeasurer(ph.grid, {}, {100, std::nan("")}), std::invalid_argument);
}

TEST(IsoSeries, ResultBeforeTheLastSliceIsRefused) {
  const testing::Phantom ph = two_beads();
  IsoSeriesMeasurer series(ph.grid, {}, {120, 140});
  series.push(0, ph.z_um[0], view_of(ph, 0));
  EXPECT_FALSE(series.complete());
  EXPECT_EQ(series.snapshot().size(), 2u);
  EXPECT_THROW(series.result(), std::logic_error);
}

}  // namespace
}  // namespace pinhole::processing
