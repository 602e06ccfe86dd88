// The measurer on clipped stacks whose rims cannot be read (clipped_rims.hpp):
// it keeps the interior's level and says why, without failing.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "pinhole/processing/streaming_measurer.hpp"

namespace pinhole::processing {
namespace {

// A 16 x 16 x 8 voxel block at 255 with salt of lower values, in a dark
// noisy field: a plateau that clips, edges one voxel wide.
MeasurementResult measure_block(int depth, double step_z_um) {
  const int w = 40, h = 40;
  Grid g{w, h, depth, 0.1946, 0.1946};
  MeasureSettings s;
  s.blur_sigma_um = std::array<double, 3>{0.1, 0.1, 0.3};
  s.min_object_um3 = 0;
  StreamingMeasurer m(g, s);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> noise(0, 20), salt(0, 9);
  std::vector<std::vector<std::uint8_t>> slices(std::size_t(depth),
                                                std::vector<std::uint8_t>(w * h));
  for (int k = 0; k < depth; ++k) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const bool in =
            x >= 12 && x < 28 && y >= 12 && y < 28 && k >= depth / 4 && k < depth - depth / 4;
        slices[std::size_t(k)][std::size_t(y * w + x)] =
            std::uint8_t(in ? (salt(rng) == 0 ? 200 : 255) : noise(rng));
      }
    }
    m.push(k, k * step_z_um, SliceView{w, h, 8, slices[std::size_t(k)].data(), 0});
  }
  return m.result();
}

bool warns(const MeasurementResult& r, const std::string& what) {
  return std::any_of(r.warnings.begin(), r.warnings.end(),
                     [&](const std::string& w) { return w.find(what) != std::string::npos; });
}

TEST(ClippedRims, ABlockWithoutRimsKeepsTheInteriorsLevelAndSaysWhy) {
  for (int depth : {4, 16}) {
    const MeasurementResult r = measure_block(depth, 1.0);
    ASSERT_TRUE(r.final);
    EXPECT_TRUE(warns(r, "more than half of the plateau is saturated")) << depth;
    EXPECT_FALSE(warns(r, "level read from the rim")) << depth;
    EXPECT_FALSE(r.objects.empty()) << depth;
  }
}

}  // namespace
}  // namespace pinhole::processing
