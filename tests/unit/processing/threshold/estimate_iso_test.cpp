#include "pinhole/processing/estimate_iso.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <random>

#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

std::vector<SliceView> views(const testing::Phantom& ph) {
  std::vector<SliceView> v;
  for (int k = 0; k < ph.grid.depth; ++k) v.push_back(testing::view_of(ph, k));
  return v;
}

testing::Ellipsoid ball(double r) {
  testing::Ellipsoid e;
  e.center_um = {4, 4, 4};
  e.semi_axes_um = {r, r, r};
  return e;
}

TEST(EstimateIso, HalfWayBetweenBackgroundAndPlateau) {
  testing::PhantomSpec spec;
  spec.width = spec.height = 44;
  spec.depth = 32;
  spec.psf_sigma_xy_um = 0.1;
  spec.psf_sigma_z_um = 0.3;
  const auto ph = testing::render(spec, {ball(2.5)});
  const IsoEstimate e = estimate_iso(views(ph));
  EXPECT_TRUE(e.valid);
  EXPECT_DOUBLE_EQ(e.background, 10);
  EXPECT_DOUBLE_EQ(e.plateau, 250);
  EXPECT_DOUBLE_EQ(e.iso, 130);
}

// Noisy interiors near the top of the range clip at 255: a median of the deep
// interior still finds the plateau, a mean would not.
TEST(EstimateIso, ClippingDoesNotBiasThePlateau) {
  testing::PhantomSpec spec;
  spec.width = spec.height = 44;
  spec.depth = 32;
  spec.plateau = 240;
  spec.photons_at_plateau = 60;  // sd ~ 31 grey levels: a good part clips
  const auto ph = testing::render(spec, {ball(2.8)});
  const IsoEstimate e = estimate_iso(views(ph));
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.plateau, 240, 6);
  EXPECT_NEAR(e.background, 10, 3);
  // The mean of the same interior reads low.
  double sum = 0;
  int n = 0;
  for (int k = 0; k < ph.grid.depth; ++k)
    for (int y = 0; y < 44; ++y)
      for (int x = 0; x < 44; ++x) {
        if (ball(2.0).normalized_radius({x * 0.1946, y * 0.1946, k * 0.2622}) < 1) {
          sum += ph.slices8[k][y * 44 + x];
          ++n;
        }
      }
  EXPECT_LT(sum / n, 240 - 3);
  EXPECT_GT(std::abs(sum / n - 240), std::abs(e.plateau - 240));
}

// Photon-limited (20 photons, PMT excess noise 1.2) so that about half the
// plateau clips at 255: the plateau mean from the clipped 8-bit data matches
// the mean of the same voxels rendered in 16 bits (nothing clipped), and the
// values restore_clipped() gives the clipped voxels match theirs, deep and on
// the blurred rim (where the plateau's clipped mean would read high).
TEST(EstimateIso, ClippedVoxelsAreRestoredToTheirMean) {
  testing::PhantomSpec spec;
  spec.width = spec.height = 56;
  spec.depth = 40;
  spec.psf_sigma_xy_um = 0.106;
  spec.psf_sigma_z_um = 0.297;
  spec.photons_at_plateau = 20;
  spec.excess_noise_factor = 1.2;
  testing::Ellipsoid e;
  e.center_um = {5.4, 5.4, 5.2};
  e.semi_axes_um = {4.2, 3.6, 3.9};
  const auto ph8 = testing::render(spec, {e});
  spec.bits = 16;
  const auto ph16 = testing::render(spec, {e});  // the same noise, unclipped
  const IsoEstimate est8 = estimate_iso(views(ph8), 2), est16 = estimate_iso(views(ph16), 2);
  ASSERT_TRUE(est8.valid);
  ASSERT_FALSE(est8.clip_table_local.empty());
  EXPECT_GT(est8.clipped_mean, 280);
  // A Gaussian tail model reads about 3 levels low here.
  EXPECT_NEAR(est8.plateau_mean, est16.plateau_mean, 2.0);
  EXPECT_NEAR(est16.plateau_mean, 250, 2.0);
  const std::size_t n = std::size_t(spec.width) * spec.height;
  std::vector<float> restored(n);
  double deep_true = 0, deep_restored = 0, rim_true = 0, rim_restored = 0;
  int deep = 0, rim = 0;
  for (int k = 0; k < spec.depth; ++k) {
    restore_clipped(est8, 8, ph8.slices8[k].data(), spec.width, spec.height, restored.data());
    for (std::size_t p = 0; p < n; ++p) {
      if (ph8.slices8[k][p] < 255) {
        ASSERT_EQ(restored[p], float(ph8.slices8[k][p]));
        continue;
      }
      const double c = ph8.coverage[k * n + p];
      if (c > 0.999) {
        deep_true += ph16.slices16[k][p];
        deep_restored += restored[p];
        ++deep;
      } else if (c > 0.6 && c < 0.9) {
        rim_true += ph16.slices16[k][p];
        rim_restored += restored[p];
        ++rim;
      }
    }
  }
  ASSERT_GT(deep, 1000);
  ASSERT_GT(rim, 200);
  EXPECT_NEAR(deep_restored / deep, deep_true / deep, 3.0);
  EXPECT_NEAR(rim_restored / rim, rim_true / rim, 8.0);
  EXPECT_GT(est8.clipped_mean - rim_true / rim, 12.0);  // what one value for all would do
}

TEST(EstimateIso, ConstantDataIsInvalid) {
  testing::PhantomSpec spec;
  spec.width = spec.height = 8;
  spec.depth = 3;
  const auto ph = testing::render(spec, std::vector<testing::Ellipsoid>{});
  const IsoEstimate e = estimate_iso(views(ph));
  EXPECT_FALSE(e.valid);
  EXPECT_FALSE(e.note.empty());
}

TEST(EstimateIso, RejectsMixedSlices) {
  std::vector<std::uint8_t> a(16), b(9);
  std::vector<SliceView> v{{4, 4, 8, a.data(), 0}, {3, 3, 8, b.data(), 0}};
  EXPECT_THROW(estimate_iso(v), std::invalid_argument);
}


// The plateau and background classes on bit masks equal the plain per-voxel
// definition (3 x 3 x (2 reach_z + 1) neighbourhood clipped to the stack:
// plateau = all bright but for the voxel itself, which may be anything;
// background = none bright), on random two-phase stacks of odd sizes, 8- and
// 16-bit, tight and strided, reach_z 1 to 3: the same histograms give the
// same estimate, field by field.
TEST(EstimateIso, MaskedClassesEqualThePerVoxelDefinition) {
  std::mt19937 rng(11);
  int compared = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const int w = 1 + int(rng() % 90), h = 1 + int(rng() % 16), d = 1 + int(rng() % 7);
    const int bits = trial % 2 ? 16 : 8;
    const int reach = 1 + trial % 3;
    const int stride_pad = trial % 3 == 0 ? 5 : 0;  // extra bytes a row
    const int bytes = bits / 8;
    const std::size_t row_bytes = std::size_t(w) * bytes + stride_pad;
    std::vector<std::vector<std::uint8_t>> data(d, std::vector<std::uint8_t>(row_bytes * h));
    std::vector<std::uint32_t> value(std::size_t(w) * h * d);
    const std::uint32_t hi = bits == 8 ? 200 : 40000, lo = bits == 8 ? 20 : 3000;
    for (int z = 0; z < d; ++z) {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          // Two phases with isolated voxels of the other phase in each.
          const bool bright = ((x / 9 + y / 5 + z / 2) % 2 == 0) != (rng() % 30 == 0);
          const std::uint32_t v = (bright ? hi : lo) + std::uint32_t(rng() % 30);
          value[(std::size_t(z) * h + y) * w + x] = v;
          if (bits == 8) {
            data[z][row_bytes * y + x] = std::uint8_t(v);
          } else {
            const std::uint16_t v16 = std::uint16_t(v);
            std::memcpy(&data[z][row_bytes * y + 2 * x], &v16, 2);
          }
        }
      }
    }
    std::vector<SliceView> v;
    for (int z = 0; z < d; ++z) {
      v.push_back(SliceView{w, h, bits, data[z].data(), stride_pad ? row_bytes : 0});
    }
    const IsoEstimate e = estimate_iso(v, reach);
    if (e.split == 0) continue;
    // Reference: the per-voxel classes and their medians.
    auto at = [&](int x, int y, int z) { return value[(std::size_t(z) * h + y) * w + x]; };
    std::vector<std::uint32_t> plateau, background;
    for (int z = 0; z < d; ++z) {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          bool all = true, none = true;
          for (int zz = std::max(0, z - reach); zz <= std::min(d - 1, z + reach); ++zz) {
            for (int yy = std::max(0, y - 1); yy <= std::min(h - 1, y + 1); ++yy) {
              for (int xx = std::max(0, x - 1); xx <= std::min(w - 1, x + 1); ++xx) {
                const bool b = at(xx, yy, zz) >= e.split;
                all = all && (b || (xx == x && yy == y && zz == z));
                none = none && !b;
              }
            }
          }
          if (all) plateau.push_back(at(x, y, z));
          if (none) background.push_back(at(x, y, z));
        }
      }
    }
    if (plateau.empty() || background.empty()) continue;  // the Otsu fallback
    auto median = [](std::vector<std::uint32_t> s) {
      std::sort(s.begin(), s.end());
      return 0.5 * (double(s[(s.size() - 1) / 2]) + double(s[s.size() / 2]));
    };
    SCOPED_TRACE(::testing::Message() << "trial " << trial << ": " << w << "x" << h << "x" << d);
    EXPECT_EQ(e.plateau, median(plateau));
    EXPECT_EQ(e.background, median(background));
    double sum = 0;
    for (std::uint32_t b : background) sum += b;
    EXPECT_DOUBLE_EQ(e.background_mean, sum / double(background.size()));
    sum = 0;  // nothing is clipped: the plateau mean is the plain mean
    for (std::uint32_t b : plateau) sum += b;
    EXPECT_NEAR(e.plateau_mean, sum / double(plateau.size()), 1e-9 * e.plateau_mean);
    ++compared;
  }
  EXPECT_GE(compared, 12);  // most stacks have both classes
}

// Counted as 8-bit slices come in z order (NeighbourhoodCounts): the same
// bits as the estimate from the slices, on stacks from 1 x 1 x 1 up, with a
// phantom's clipped plateau and with random two-phase data whose splits fall
// anywhere, for every reach.
void expect_the_same_estimate_counted(const std::vector<std::vector<std::uint8_t>>& slices, int w, int h,
                                      int reach) {
  const int d = int(slices.size());
  std::vector<SliceView> v;
  for (const auto& s : slices) v.push_back(SliceView{w, h, 8, s.data(), 0});
  const IsoEstimate whole = estimate_iso(v, reach);
  NeighbourhoodCounts counts(w, h, d, reach);
  std::vector<std::uint64_t> counted;
  // Odd slices come with an owner (read in place): a copy only the counts
  // keep, which they must keep alive while their z window holds it, and no longer.
  std::vector<std::weak_ptr<const std::vector<std::uint8_t>>> owned(static_cast<std::size_t>(d));
  for (int z = 0; z < d; ++z) {
    if (z + 1 < d) {
      const std::vector<std::uint64_t> so_far = counted.empty() ? std::vector<std::uint64_t>(256) : counted;
      EXPECT_THROW(estimate_iso(so_far, counts), std::logic_error);
    }
    if (z % 2 == 1) {
      auto copy = std::make_shared<const std::vector<std::uint8_t>>(slices[std::size_t(z)]);
      owned[std::size_t(z)] = copy;
      counts.add(copy->data(), copy);
    } else {
      counts.add(slices[std::size_t(z)].data());
    }
    count_samples(v[std::size_t(z)], counted);
    for (int j = 1; j <= z; j += 2) {
      EXPECT_EQ(owned[std::size_t(j)].expired(), j < z - 2 * reach) << "slice " << j << " after " << z;
    }
  }
  EXPECT_THROW(counts.add(slices[0].data()), std::logic_error);
  const IsoEstimate live = estimate_iso(counted, counts);
  for (double IsoEstimate::*field : {&IsoEstimate::iso, &IsoEstimate::background, &IsoEstimate::plateau,
                                      &IsoEstimate::split, &IsoEstimate::background_mean,
                                      &IsoEstimate::clipped_mean, &IsoEstimate::plateau_mean,
                                      &IsoEstimate::background_variance, &IsoEstimate::plateau_variance,
                                      &IsoEstimate::clipped_second_moment}) {
    EXPECT_EQ(std::memcmp(&(whole.*field), &(live.*field), sizeof(double)), 0);
  }
  EXPECT_EQ(whole.valid, live.valid);
  EXPECT_EQ(whole.note, live.note);
  EXPECT_EQ(whole.clip_table_value, live.clip_table_value);
}

TEST(EstimateIso, ClassesCountedAsTheSlicesComeGiveTheSameEstimate) {
  testing::PhantomSpec spec;
  spec.width = 44;
  spec.height = 37;
  spec.depth = 30;
  spec.psf_sigma_xy_um = 0.1;
  spec.psf_sigma_z_um = 0.3;
  spec.photons_at_plateau = 20;  // clipped plateau voxels
  spec.excess_noise_factor = 1.2;
  const auto ph = testing::render(spec, {ball(2.6)});
  for (int reach : {1, 2, 3, 8}) {
    SCOPED_TRACE("phantom, reach_z " + std::to_string(reach));
    expect_the_same_estimate_counted(ph.slices8, spec.width, spec.height, reach);
  }
  std::mt19937 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 1 + int(rng() % 40), h = 1 + int(rng() % 12), d = 1 + int(rng() % 9);
    const int reach = 1 + trial % 4;
    std::vector<std::vector<std::uint8_t>> slices(std::size_t(d), std::vector<std::uint8_t>(std::size_t(w) * h));
    const unsigned hi = 100 + rng() % 156, lo = rng() % 60;
    for (int z = 0; z < d; ++z) {
      for (int p = 0; p < w * h; ++p) {
        const bool bright = ((p % w) / 5 + p / w / 3 + z / 2) % 2 == 0 || rng() % 20 == 0;
        slices[std::size_t(z)][std::size_t(p)] = std::uint8_t(std::min(255u, (bright ? hi : lo) + unsigned(rng() % 40)));
      }
    }
    SCOPED_TRACE("random " + std::to_string(w) + " x " + std::to_string(h) + " x " + std::to_string(d) +
                 ", reach_z " + std::to_string(reach));
    expect_the_same_estimate_counted(slices, w, h, reach);
  }
}

// At a few photons per plateau voxel hardly any neighbourhood over a wide z
// reach (4 slices up and down here) lies wholly above the split; the plateau
// is then read where it lies above a lower level, and the interior's mean is
// near the plateau's (from the few voxels left at the split it was tens of
// per cent off). At 5 photons even half the split leaves a small class that
// leans towards the rim: 7.5 % low on this ball.
TEST(EstimateIso, FewPhotonsStillFindThePlateau) {
  testing::PhantomSpec spec;
  spec.width = spec.height = 48;
  spec.depth = 64;
  spec.step_z_um = 0.1311;
  spec.psf_sigma_xy_um = 0.106;
  spec.psf_sigma_z_um = 0.297;
  spec.plateau = 120;
  spec.excess_noise_factor = 1.2;
  testing::Ellipsoid e = ball(3.0);
  e.center_um = {4.7, 4.6, 4.2};
  for (const auto& [photons, tolerance] : {std::pair{5.0, 0.08}, {7.0, 0.03}, {9.0, 0.03}}) {
    spec.photons_at_plateau = photons;
    spec.noise_seed = std::uint64_t(photons);
    const auto ph = testing::render(spec, {e});
    const IsoEstimate est = estimate_iso(views(ph), 4);
    SCOPED_TRACE(photons);
    ASSERT_TRUE(est.valid);
    EXPECT_NEAR(est.plateau_mean / 120, 1, tolerance);
    EXPECT_NEAR(est.background_mean / 10, 1, 0.1);
    EXPECT_NE(est.note.find("noisy plateau"), std::string::npos) << est.note;
    expect_the_same_estimate_counted(ph.slices8, spec.width, spec.height, 4);
  }
  // Well exposed, the split's own class is kept.
  spec.photons_at_plateau = 30;
  spec.plateau = 200;
  const IsoEstimate bright = estimate_iso(views(testing::render(spec, {e})), 4);
  EXPECT_EQ(bright.note.find("noisy plateau"), std::string::npos) << bright.note;
}

// Read one slice at a time (a stack held in a SliceStore): the same bits as
// the whole stack at once, each slice read twice, and no more than
// reach_z + 1 of them alive at once (each read's owner counts itself).
TEST(EstimateIso, SlicesReadOneAtATimeGiveTheSameEstimate) {
  testing::PhantomSpec spec;
  spec.width = spec.height = 44;
  spec.depth = 30;
  spec.psf_sigma_xy_um = 0.1;
  spec.psf_sigma_z_um = 0.3;
  spec.photons_at_plateau = 20;  // clipped plateau voxels: the clip model too
  spec.excess_noise_factor = 1.2;
  const auto ph = testing::render(spec, {ball(2.6)});
  for (int reach : {1, 2, 3}) {
    SCOPED_TRACE("reach_z " + std::to_string(reach));
    const IsoEstimate whole = estimate_iso(views(ph), reach);
    int reads = 0, alive = 0, most_alive = 0;
    const IsoEstimate one_by_one = estimate_iso(
        ph.grid.depth,
        [&](int z) {
          ++reads;
          most_alive = std::max(most_alive, ++alive);
          std::shared_ptr<const void> owner(nullptr, [&](const void*) { --alive; });
          return ReadSlice{testing::view_of(ph, z), owner};
        },
        reach);
    EXPECT_EQ(reads, 2 * ph.grid.depth);
    EXPECT_LE(most_alive, reach + 2);  // the one being read, and reach + 1 kept
    for (double IsoEstimate::*field : {&IsoEstimate::iso, &IsoEstimate::background, &IsoEstimate::plateau,
                                        &IsoEstimate::split, &IsoEstimate::background_mean,
                                        &IsoEstimate::clipped_mean, &IsoEstimate::plateau_mean,
                                        &IsoEstimate::background_variance, &IsoEstimate::plateau_variance}) {
      EXPECT_EQ(std::memcmp(&(whole.*field), &(one_by_one.*field), sizeof(double)), 0);
    }
    EXPECT_NE(whole.clipped_mean, 255.0);  // the clip model was exercised
    EXPECT_EQ(whole.clip_table_value, one_by_one.clip_table_value);
    // With the histogram counted as the slices came (here in reverse), each
    // slice is read once.
    std::vector<std::uint64_t> counted;
    for (int z = ph.grid.depth - 1; z >= 0; --z) count_samples(testing::view_of(ph, z), counted);
    reads = 0;
    const IsoEstimate read_once = estimate_iso(
        ph.grid.depth, [&](int z) { ++reads; return ReadSlice{testing::view_of(ph, z), nullptr}; }, reach, &counted);
    EXPECT_EQ(reads, ph.grid.depth);
    for (double IsoEstimate::*field : {&IsoEstimate::iso, &IsoEstimate::plateau_mean, &IsoEstimate::clipped_mean,
                                        &IsoEstimate::background_variance}) {
      EXPECT_EQ(std::memcmp(&(whole.*field), &(read_once.*field), sizeof(double)), 0);
    }
  }
  std::vector<std::uint64_t> h8;
  count_samples(testing::view_of(ph, 0), h8);
  std::vector<std::uint16_t> wide(44 * 44, 1);
  EXPECT_THROW(count_samples(SliceView{44, 44, 16, wide.data(), 0}, h8), std::invalid_argument);
  EXPECT_THROW(estimate_iso(
                   2, [&](int) { return ReadSlice{SliceView{44, 44, 16, wide.data(), 0}, nullptr}; }, 1, &h8),
               std::invalid_argument);  // an 8-bit histogram for 16-bit slices
}

}  // namespace
}  // namespace pinhole::processing
