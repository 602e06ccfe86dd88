// The dividing-cubes tables of docs/measurement.md ("Dividing cubes"):
// volume and area error against the smallest cube's size (levels 0..5) over
// balls and rotated ellipsoids, and against orientation, on the report's
// voxels. Prints the tables as markdown and checks what the doc says of them.
//   processing_dividing_cubes_study_test   (label accuracy; about 10 s)

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "support/dividing_study_cases.hpp"
#include "support/error_summary.hpp"

namespace pinhole::processing {
namespace {

using testing::DividingErrors;
using testing::ErrorSummary;

constexpr int kLevels = 5;

TEST(DividingCubesStudy, ErrorAgainstTheSmallestCube) {
  const auto cases = testing::dividing_cases();
  std::vector<std::vector<DividingErrors>> at(cases.size());
  std::vector<double> marching(cases.size());  // marching cubes' volume, no prefilter
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto ph = testing::render(cases[i].spec, {cases[i].ellipsoid});
    for (int levels = 0; levels <= kLevels; ++levels) {
      at[i].push_back(testing::dividing_errors(ph, cases[i].ellipsoid, levels));
    }
    MeasureSettings mc;
    mc.iso = 130;
    mc.prefilter = Prefilter::None;
    marching[i] = testing::measure(ph, mc).objects.at(0).volume_um3;
  }
  std::printf(
      "\n| levels | smallest cube | volume error: mean, worst | distance to level %d (RMS) |"
      " volume against marching cubes: worst | area error: mean, worst |"
      " area against the exposed-face limit: worst |\n",
      kLevels);
  std::printf("|---|---|---|---|---|---|---|\n");
  for (int levels = 0; levels <= kLevels; ++levels) {
    ErrorSummary volume{"volume"}, area{"area"}, limit{"limit"}, distance{"distance"},
        against_mc{"marching"};
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const DividingErrors& e = at[i][levels];
      ASSERT_EQ(e.objects, 1);
      volume.add(e.volume_pct);
      area.add(e.area_pct);
      limit.add(e.area_vs_limit_pct);
      distance.add(100 * (e.volume_um3 / at[i][kLevels].volume_um3 - 1));
      against_mc.add(100 * (e.volume_um3 / marching[i] - 1));
    }
    const double worst_v = volume.worst * (volume.mean() < 0 ? -1 : 1);
    std::printf(
        "| %d | 1/%d voxel | %+.2f %%, %+.2f %% | %.4f %% | %.2f %% | %+.1f %%, %+.1f %% | %.2f %% "
        "|\n",
        levels, 1 << levels, volume.mean(), worst_v, std::sqrt(distance.sum2 / distance.n),
        against_mc.worst, area.mean(), area.worst, limit.worst);
    EXPECT_LT(volume.worst, levels == 0 ? 1.5 : 1.0) << levels;
    EXPECT_LT(limit.worst, 1.5) << levels;
    EXPECT_GT(area.mean(), 47.0) << levels;  // never converges
    if (levels >= 1) {
      EXPECT_LT(against_mc.worst, levels >= 4 ? 0.15 : 0.25) << levels;
    }
    if (levels >= 3) {
      EXPECT_LT(std::sqrt(distance.sum2 / distance.n), 0.01) << levels;
    }
  }
}

TEST(DividingCubesStudy, ErrorAgainstOrientation) {
  std::mt19937_64 rng(12);
  std::printf(
      "\n| 3.5 x 3.5 x 1.2 um ellipsoid | area error, level 0 | level 4 | exposed-face limit |"
      " volume error, level 4 |\n|---|---|---|---|---|\n");
  double lo = 1e9, hi = -1e9;
  for (const auto& o : testing::oblate_orientations()) {
    const testing::DividingCase c = testing::dividing_case(testing::oblate(o.rotation), rng);
    const auto ph = testing::render(c.spec, {c.ellipsoid});
    const DividingErrors l0 = testing::dividing_errors(ph, c.ellipsoid, 0);
    const DividingErrors l4 = testing::dividing_errors(ph, c.ellipsoid, 4);
    const double limit_pct = 100 * (testing::exposed_face_limit(c.ellipsoid) /
                                        testing::ellipsoid_area(c.ellipsoid.semi_axes_um) -
                                    1);
    std::printf("| %s | %+.1f %% | %+.1f %% | %+.1f %% | %+.2f %% |\n", o.name, l0.area_pct,
                l4.area_pct, limit_pct, l4.volume_pct);
    EXPECT_LT(std::abs(l4.area_vs_limit_pct), 1.0) << o.name;
    EXPECT_LT(std::abs(l4.volume_pct), 1.0) << o.name;
    lo = std::min(lo, l4.area_pct), hi = std::max(hi, l4.area_pct);
  }
  EXPECT_GT(hi - lo, 15.0);
}

}  // namespace
}  // namespace pinhole::processing
