// Per-object levels (docs/measurement.md, "Per-object level"): the iso
// derivatives of a patch's volume and area, and the measurer moving each
// object to its own level to first order.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "measure/slab_polygonizer.hpp"
#include "measure/surface_integrals.hpp"
#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::Phantom;
using testing::PhantomSpec;

// A smooth field of a few Gaussian blobs on a w x h x d grid (x fastest).
std::vector<float> blobs(int w, int h, int d) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  struct Blob {
    double x, y, z, s, a;
  };
  std::vector<Blob> b;
  for (int i = 0; i < 4; ++i) b.push_back({2 + u(rng) * (w - 4), 2 + u(rng) * (h - 4), 2 + u(rng) * (d - 4), 1.5 + u(rng), 150 + 100 * u(rng)});
  std::vector<float> v(std::size_t(w) * h * d);
  for (int z = 0; z < d; ++z)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double f = 10;
        for (const Blob& q : b) {
          const double r2 = (x - q.x) * (x - q.x) + (y - q.y) * (y - q.y) + (z - q.z) * (z - q.z);
          f += q.a * std::exp(-r2 / (2 * q.s * q.s));
        }
        v[(std::size_t(z) * h + y) * w + x] = float(f);
      }
  return v;
}

// Volume and area of the whole field's surface at iso (one patch, all
// triangles), with their iso derivatives; pixel 0.2 x 0.3 um, slices at z^1.1.
mc::PatchSums integrate(const std::vector<float>& values, int w, int h, int d, double iso) {
  const int pw = w + 2, ph = h + 2, pd = d + 2;
  std::vector<mc::SliceSamples> slice(static_cast<std::size_t>(pd));
  std::vector<mc::SliceMask> in(static_cast<std::size_t>(pd));
  for (int z = 0; z < pd; ++z) {
    auto& s = slice[std::size_t(z)];
    s.width = w;
    s.height = h;
    s.type = mc::SliceSamples::Type::F32;
    s.pad = 0;
    if (z == 0 || z == pd - 1) {
      in[std::size_t(z)].clear(pw, ph);
    } else {
      s.data = values.data() + std::size_t(z - 1) * w * h;
      in[std::size_t(z)].classify(s, iso);
    }
  }
  mc::PatchSums sums;
  for (int s = 0; s + 1 < pd; ++s) {
    mc::SlabInput input;
    input.lower = slice[std::size_t(s)];
    input.upper = slice[std::size_t(s + 1)];
    input.lower_in = &in[std::size_t(s)];
    input.upper_in = &in[std::size_t(s + 1)];
    input.pixel_x_um = 0.2;
    input.pixel_y_um = 0.3;
    input.z_lower_um = std::pow(double(s), 1.1);
    input.z_upper_um = std::pow(double(s + 1), 1.1);
    input.iso = iso;
    input.level_derivative = true;
    mc::polygonize_slab(
        input,
        [&](const mc::CubeLoop& loop) {
          ASSERT_NE(loop.vertex_derivative, nullptr);
          const auto& p = *loop.vertex;
          const auto& dp = *loop.vertex_derivative;
          for (int t = loop.entry->loop_triangle_begin[loop.loop]; t < loop.entry->loop_triangle_begin[loop.loop + 1];
               ++t) {
            const auto& tri = loop.entry->triangles[t];
            sums.add_triangle<false>(p[tri[0]], p[tri[1]], p[tri[2]]);
            sums.add_level_derivative(p[tri[0]], p[tri[1]], p[tri[2]], dp[tri[0]], dp[tri[1]], dp[tri[2]]);
          }
        },
        [](int, int, int, bool) {});
  }
  return sums;
}

// dV/diso and dA/diso against central differences of the volume and area.
TEST(ObjectLevel, PatchDerivativesMatchCentralDifferences) {
  const int w = 14, h = 12, d = 11;
  const auto v = blobs(w, h, d);
  for (double iso : {60.0, 97.5, 140.0}) {
    const mc::PatchSums at = integrate(v, w, h, d, iso);
    const double eps = 1e-3;
    const mc::PatchSums up = integrate(v, w, h, d, iso + eps), down = integrate(v, w, h, d, iso - eps);
    ASSERT_EQ(up.triangles, down.triangles) << "the surface's topology changed within +-eps";
    const double dv = (up.volume - down.volume) / (2 * eps), da = (up.area - down.area) / (2 * eps);
    ASSERT_LT(at.dvolume, 0);  // a higher level, a smaller object
    EXPECT_NEAR(at.dvolume, dv, 1e-6 * std::abs(dv)) << "iso " << iso;
    EXPECT_NEAR(at.darea, da, 1e-6 * std::abs(da)) << "iso " << iso;
  }
}

// Two photon-limited objects in one 16-bit field (nothing clips, so a
// numeric iso sees the same data as the auto one): each object's numbers
// moved to its own level agree with a measurement at that level, to first
// order (here to about 2e-6; a level a grey level off moves these volumes by
// about 0.5 %), and they are the same bits for any arrival order and thread
// count.
PhantomSpec two_object_spec() {
  PhantomSpec s;
  s.width = 60;
  s.height = 34;
  s.depth = 30;
  s.psf_sigma_xy_um = 0.106;
  s.psf_sigma_z_um = 0.297;
  s.supersampling = 3;
  s.photons_at_plateau = 18;
  s.excess_noise_factor = 1.2;
  s.noise_seed = 7;
  s.bits = 16;
  return s;
}

TEST(ObjectLevel, EachObjectAtItsOwnLevelToFirstOrder) {
  Ellipsoid a, b;
  a.center_um = {3.2, 3.3, 3.9};
  a.semi_axes_um = {2.2, 1.8, 1.6};
  b.center_um = {8.6, 3.2, 3.8};
  b.semi_axes_um = {1.9, 1.9, 1.7};
  std::mt19937_64 rng(3);
  b.rotation = testing::random_rotation(rng);
  const Phantom ph = testing::render(two_object_spec(), {a, b});
  MeasureSettings s;
  s.blur_sigma_um = ph.blur_sigma_um;
  const MeasurementResult r = testing::measure(ph, s);
  ASSERT_EQ(r.objects.size(), 2u);
  ASSERT_GT(r.contrast_steps, 0);
  double moved = 0;
  for (const ObjectMeasurement& o : r.objects) {
    moved = std::max(moved, std::abs(o.iso - r.iso));
    MeasureSettings at_own = s;
    at_own.iso = o.iso;
    const MeasurementResult own = testing::measure(ph, at_own);
    const ObjectMeasurement* same = nullptr;
    for (const ObjectMeasurement& x : own.objects) {
      if (std::abs(x.centroid_um[0] - o.centroid_um[0]) < 0.5) same = &x;
    }
    ASSERT_NE(same, nullptr);
    EXPECT_NEAR(o.volume_um3 / same->volume_um3 - 1, 0, 2e-5) << "object at x " << o.centroid_um[0];
  }
  // Not a trivial case: some object's level is off the channel's by more than
  // a tenth of a grey level (its volume by about 0.03 %).
  EXPECT_GT(moved, 0.1);

  // A dual-pass scan (even slices, then odd; the level from pass 1, stride 2)
  // measured live and its file measured afterwards in z order with the same
  // stride: the same bits, and the objects still get their own levels.
  MeasureSettings pass_one = s;
  pass_one.auto_iso_stride = 2;
  std::vector<int> dual;
  for (int k = 0; k < ph.grid.depth; k += 2) dual.push_back(k);
  for (int k = 1; k < ph.grid.depth; k += 2) dual.push_back(k);
  const MeasurementResult live = testing::measure(ph, pass_one, dual), file = testing::measure(ph, pass_one);
  ASSERT_EQ(live.objects.size(), 2u);
  ASSERT_EQ(file.objects.size(), 2u);
  double moved_dual = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(live.objects[i].iso, file.objects[i].iso);
    EXPECT_EQ(live.objects[i].volume_um3, file.objects[i].volume_um3);
    EXPECT_EQ(live.objects[i].area_um2, file.objects[i].area_um2);
    moved_dual = std::max(moved_dual, std::abs(live.objects[i].iso - live.iso));
  }
  EXPECT_GT(moved_dual, 0.05);

  // The same bits in reverse order and on two threads.
  std::vector<int> reverse = testing::in_order(ph.grid.depth);
  std::reverse(reverse.begin(), reverse.end());
  MeasureSettings two = s;
  two.threads = 2;
  for (const MeasurementResult& x : {testing::measure(ph, s, reverse), testing::measure(ph, two)}) {
    ASSERT_EQ(x.objects.size(), r.objects.size());
    for (std::size_t i = 0; i < r.objects.size(); ++i) {
      EXPECT_EQ(x.objects[i].iso, r.objects[i].iso);
      EXPECT_EQ(x.objects[i].volume_um3, r.objects[i].volume_um3);
      EXPECT_EQ(x.objects[i].area_um2, r.objects[i].area_um2);
    }
  }
}

}  // namespace
}  // namespace pinhole::processing
