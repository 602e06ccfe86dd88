#include "measure/slice_labels.hpp"

#include "measure/face_decider.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <random>

namespace pinhole::processing {
namespace {

// Real float pixels, classified against iso 100 and labelled.
struct Labelled {
  std::vector<float> values;
  mc::SliceSamples samples;
  mc::SliceMask mask;
  mc::SliceLabels labels;
  Labelled(std::vector<float> v, int w, int h, AmbiguityMode mode) : values(std::move(v)) {
    samples.data = values.data();
    samples.type = mc::SliceSamples::Type::F32;
    samples.width = w;
    samples.height = h;
    samples.pad = 0;
    mask.classify(samples, 100);
    mc::label_slice(mask, samples, 100, mode, labels);
  }
  int at(int x, int y) const { return labels.label_at(x + 1, y + 1); }  // real coordinates
};

// 2x2 real pixels with a diagonal pair of in-pixels.
std::vector<float> diagonal(float in_value) { return {in_value, 0.f, 0.f, in_value}; }

TEST(SliceLabels, DiagonalsJoinExactlyWhenTheFaceDecisionJoinsThem) {
  // Strong in-corners: the saddle is above iso, the asymptotic decider joins.
  Labelled l(diagonal(250), 2, 2, AmbiguityMode::Asymptotic);
  EXPECT_EQ(l.at(0, 0), l.at(1, 1));
  // Weak in-corners: separated (the out-pixels join across instead, but they
  // are joined through the padding ring anyway).
  Labelled weak(diagonal(110), 2, 2, AmbiguityMode::Asymptotic);
  EXPECT_NE(weak.at(0, 0), weak.at(1, 1));
  EXPECT_EQ(weak.labels.count, 3);
  // Fixed modes.
  EXPECT_EQ(Labelled(diagonal(110), 2, 2, AmbiguityMode::LargerVolume).labels.count, 2);
  Labelled smaller(diagonal(250), 2, 2, AmbiguityMode::SmallerVolume);
  EXPECT_NE(smaller.at(0, 0), smaller.at(1, 1));
}

TEST(SliceLabels, CountsVoxelsAndFlagsTheBorderInRasterOrder) {
  // 5x3 real pixels: a 2-pixel object touching x = 0, one interior pixel.
  std::vector<float> v(15, 0.f);
  v[1 * 5 + 0] = v[2 * 5 + 0] = v[1 * 5 + 3] = 200;
  Labelled l(v, 5, 3, AmbiguityMode::Asymptotic);
  ASSERT_EQ(l.labels.count, 3);  // background, edge object, interior object
  EXPECT_EQ(l.labels.label_at(0, 0), 0);
  EXPECT_FALSE(l.labels.is_in[0]);
  EXPECT_TRUE(l.labels.edge[0]);
  const int edge_obj = l.at(0, 1), inner = l.at(3, 1);
  EXPECT_EQ(edge_obj, 1);
  EXPECT_EQ(inner, 2);
  EXPECT_EQ(l.labels.voxels[edge_obj], 2u);
  EXPECT_EQ(l.labels.voxels[inner], 1u);
  EXPECT_TRUE(l.labels.edge[edge_obj]);
  EXPECT_FALSE(l.labels.edge[inner]);
}

// The same partition, numbering, voxel counts and border flags as a plain
// pixel-by-pixel union-find with the same joining rules, on random slices
// wider than a mask word (so runs and checkerboards straddle words).
TEST(SliceLabels, RunLabelsEqualPixelLabelsOnRandomSlices) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 1 + int(rng() % 150), h = 1 + int(rng() % 12);
    std::vector<float> v(std::size_t(w) * h);
    const int density = int(rng() % 100);
    for (float& x : v) x = int(rng() % 100) < density ? 100.f + float(rng() % 150) : float(rng() % 100);
    // Rows with no in-pixel, alone and in runs (labelling passes over them).
    if (trial % 2) {
      for (int y = 0; y < h; ++y) {
        if (rng() % 3 == 0) std::fill_n(v.begin() + std::ptrdiff_t(y) * w, w, 50.f);
      }
    }
    const AmbiguityMode mode = trial % 3 == 0   ? AmbiguityMode::LargerVolume
                               : trial % 3 == 1 ? AmbiguityMode::SmallerVolume
                                                : AmbiguityMode::Asymptotic;
    Labelled l(v, w, h, mode);

    const int pw = w + 2, ph = h + 2;
    auto val = [&](int x, int y) { return l.samples.at(x, y); };
    auto in = [&](int x, int y) { return val(x, y) >= 100; };
    std::vector<int> parent(std::size_t(pw) * ph);
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = int(i);
    std::function<int(int)> find = [&](int n) { return parent[n] == n ? n : parent[n] = find(parent[n]); };
    auto unite = [&](int a, int b) {
      a = find(a), b = find(b);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    };
    for (int y = 0; y < ph; ++y) {
      for (int x = 0; x < pw; ++x) {
        const int p = y * pw + x;
        if (x > 0 && in(x, y) == in(x - 1, y)) unite(p, p - 1);
        if (y > 0 && in(x, y) == in(x, y - 1)) unite(p, p - pw);
        if (x > 0 && y > 0 && in(x - 1, y - 1) == in(x, y) && in(x, y - 1) == in(x - 1, y) &&
            in(x - 1, y - 1) != in(x, y - 1)) {
          const bool a = in(x - 1, y - 1);
          const int pi = a ? p - pw - 1 : p - pw, qi = a ? p : p - 1;
          const int ri = a ? p - pw : p - pw - 1, si = a ? p - 1 : p;
          auto value = [&](int i) { return val(i % pw, i / pw); };
          if (mc::join_in_corners(value(pi), value(qi), value(ri), value(si), 100, mode)) {
            unite(pi, qi);
          } else {
            unite(ri, si);
          }
        }
      }
    }
    std::map<int, int> number;
    std::vector<std::uint64_t> voxels;
    std::vector<int> edge;
    for (int y = 0; y < ph; ++y) {
      for (int x = 0; x < pw; ++x) {
        const int r = find(y * pw + x);
        const auto [it, inserted] = number.try_emplace(r, int(number.size()));
        if (inserted) {
          voxels.push_back(0);
          edge.push_back(0);
        }
        const int label = it->second;
        ASSERT_EQ(l.labels.label_at(x, y), label) << "trial " << trial << " at " << x << "," << y;
        const bool ring = x == 0 || y == 0 || x == pw - 1 || y == ph - 1;
        const bool next_to_ring = x == 1 || y == 1 || x == pw - 2 || y == ph - 2;
        if (!ring && in(x, y)) ++voxels[label];
        if (ring || (in(x, y) && next_to_ring)) edge[label] = 1;
      }
    }
    ASSERT_EQ(l.labels.count, int(number.size()));
    for (int i = 0; i < l.labels.count; ++i) {
      EXPECT_EQ(l.labels.voxels[i], voxels[i]) << "trial " << trial << " label " << i;
      EXPECT_EQ(int(l.labels.edge[i]), edge[i]) << "trial " << trial << " label " << i;
    }
  }
}

// A cursor answers as label_at() does, in the polygoniser's order (x growing
// along a row with a step back at most, rows in any order) and out of it.
TEST(SliceLabels, ACursorGivesLabelAtsAnswers) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 1 + int(rng() % 150), h = 1 + int(rng() % 12);
    std::vector<float> v(std::size_t(w) * h);
    for (float& x : v) x = rng() % 2 ? 150.f : 50.f;
    Labelled l(v, w, h, AmbiguityMode::Asymptotic);
    const int pw = w + 2, ph = h + 2;
    mc::SliceLabels::Cursor cursor(l.labels);
    for (int y = 0; y < ph; ++y) {
      for (int x = 0; x + 1 < pw; ++x) {
        for (int dx : {1, 0}) {  // a cube's +x corner, then its -x one
          ASSERT_EQ(cursor.label_at(x + dx, y), l.labels.label_at(x + dx, y)) << "trial " << trial;
        }
      }
    }
    for (int i = 0; i < 200; ++i) {  // random lookups
      const int x = int(rng() % unsigned(pw)), y = int(rng() % unsigned(ph));
      ASSERT_EQ(cursor.label_at(x, y), l.labels.label_at(x, y)) << "trial " << trial;
    }
  }
}

}  // namespace
}  // namespace pinhole::processing
