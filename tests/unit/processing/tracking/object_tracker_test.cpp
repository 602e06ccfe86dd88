// ObjectTracker: ids kept through drift, swelling, shuffled object order and
// touching neighbours; new, missing, merged, ended and border states.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "pinhole/processing/object_tracking.hpp"

namespace pinhole::processing {
namespace {

using Vec = std::array<double, 3>;

// A cell as the measurer reports it: an ellipsoid's centroid, box and volume.
ObjectMeasurement cell(const Vec& centre, const Vec& semi_axes, bool border = false) {
  ObjectMeasurement o;
  o.centroid_um = centre;
  for (int i = 0; i < 3; ++i) {
    o.bbox_min_um[i] = centre[i] - semi_axes[i];
    o.bbox_max_um[i] = centre[i] + semi_axes[i];
  }
  o.enclosed_volume_um3 = o.volume_um3 =
      4.0 / 3.0 * M_PI * semi_axes[0] * semi_axes[1] * semi_axes[2];
  o.touches_border = border;
  return o;
}

// Two touching cells merged by the measurer into one object.
ObjectMeasurement merged(const ObjectMeasurement& a, const ObjectMeasurement& b) {
  ObjectMeasurement o = a;
  const double va = a.enclosed_volume_um3, vb = b.enclosed_volume_um3;
  for (int i = 0; i < 3; ++i) {
    o.centroid_um[i] = (va * a.centroid_um[i] + vb * b.centroid_um[i]) / (va + vb);
    o.bbox_min_um[i] = std::min(a.bbox_min_um[i], b.bbox_min_um[i]);
    o.bbox_max_um[i] = std::max(a.bbox_max_um[i], b.bbox_max_um[i]);
  }
  o.enclosed_volume_um3 = o.volume_um3 = va + vb;
  return o;
}

// The track id each labelled cell got at one point (objects listed in shuffled order).
std::map<int, int> ids_of(ObjectTracker& tracker,
                          std::vector<std::pair<int, ObjectMeasurement>> labelled,
                          std::mt19937& rng) {
  std::shuffle(labelled.begin(), labelled.end(), rng);
  std::vector<ObjectMeasurement> objects;
  for (const auto& [label, o] : labelled) objects.push_back(o);
  std::map<int, int> ids;
  for (const TrackPoint& p : tracker.add_time_point(objects)) {
    if (p.object >= 0) ids[labelled[static_cast<std::size_t>(p.object)].first] = p.track_id;
  }
  return ids;
}

TEST(ObjectTracker, DriftingSwellingCellsKeepTheirIdsInShuffledOrder) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int cells = 3 + static_cast<int>(seed % 5);
    std::vector<Vec> centre, axes, drift;
    for (int c = 0; c < cells; ++c) {
      // A row of cells 2 um apart at the least, drifting up to 0.4 um per point.
      const Vec a{4.0 + u(rng), 3.5 + 0.5 * u(rng), 3.0 + 0.5 * u(rng)};
      centre.push_back({c * (2.0 * 5.0 + 2.0), 10.0 * u(rng), 8.0});
      axes.push_back(a);
      drift.push_back({0.4 * u(rng), 0.4 * u(rng), 0.1 * u(rng)});
    }
    ObjectTracker tracker;
    std::map<int, int> first;
    for (int t = 0; t < 40; ++t) {
      // Volume steps to +25 % with a time constant of 3 points, then back towards +5 %.
      const double swell = 1.0 + 0.25 * (1 - std::exp(-t / 3.0)) - 0.2 * (1 - std::exp(-t / 15.0));
      std::vector<std::pair<int, ObjectMeasurement>> labelled;
      for (int c = 0; c < cells; ++c) {
        const double k = std::cbrt(swell);
        Vec p{};
        for (int i = 0; i < 3; ++i) p[i] = centre[c][i] + t * drift[c][i] + 0.05 * u(rng);
        labelled.emplace_back(c, cell(p, {k * axes[c][0], k * axes[c][1], k * axes[c][2]}));
      }
      const auto ids = ids_of(tracker, labelled, rng);
      ASSERT_EQ(ids.size(), static_cast<std::size_t>(cells)) << "seed " << seed << " point " << t;
      if (t == 0) first = ids;
      EXPECT_EQ(ids, first) << "seed " << seed << " point " << t;
    }
    EXPECT_EQ(tracker.tracks_started(), cells) << "seed " << seed;
  }
}

TEST(ObjectTracker, SteadyDriftFasterThanTheMatchRadiusIsFollowedByPrediction) {
  ObjectTracker tracker;
  // 0.9 radii per point, beyond max_shift_radii from the last place but not
  // from the predicted one; the first step (no velocity yet) is half a radius.
  double x = 0;
  for (int t = 0; t < 20; ++t) {
    const auto points = tracker.add_time_point({cell({x, 0, 0}, {4, 4, 4})});
    ASSERT_EQ(points.size(), 1u) << "point " << t;
    EXPECT_EQ(points.front().track_id, 1) << "point " << t;
    x += (t == 0 ? 0.5 : 0.9) * 4.0;
  }
}

TEST(ObjectTracker, TouchingPairsAreNotSwapped) {
  int cases = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // Two cells in contact (centres one sum of semi-axes apart along a random
    // direction in the focal plane), jostling by up to a fifth of a radius.
    const double ra = 4.0 + u(rng), rb = 4.0 + u(rng);
    const double angle = M_PI * u(rng);
    const Vec dir{std::cos(angle), std::sin(angle), 0.0};
    const Vec drift{0.3 * u(rng), 0.3 * u(rng), 0.0};
    ObjectTracker tracker;
    std::map<int, int> first;
    for (int t = 0; t < 15; ++t) {
      const double jitter = 0.2 * u(rng);
      Vec a{}, b{};
      for (int i = 0; i < 3; ++i) {
        a[i] = t * drift[i] - (0.5 + 0.05 * jitter) * (ra + rb) * dir[i] * 0.5 + jitter * ra * 0.5;
        b[i] = t * drift[i] + (0.5 + 0.05 * jitter) * (ra + rb) * dir[i] * 0.5 - jitter * rb * 0.5;
      }
      a[2] = b[2] = 8.0;
      const auto ids = ids_of(
          tracker, {{0, cell(a, {ra, ra, 0.8 * ra})}, {1, cell(b, {rb, rb, 0.8 * rb})}}, rng);
      ASSERT_EQ(ids.size(), 2u);
      if (t == 0) first = ids;
      EXPECT_EQ(ids, first) << "seed " << seed << " point " << t;
    }
    ++cases;
  }
  EXPECT_EQ(cases, 200);
}

TEST(ObjectTracker, AMergedPairKeepsBothIdsWhenItSplitsAgain) {
  ObjectTracker tracker;
  const auto a = cell({0, 0, 5}, {4, 4, 3});
  const auto b = cell({8.2, 0, 5}, {4, 4, 3});
  auto first = tracker.add_time_point({a, b});
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(first[0].state, TrackState::New);
  const auto joined = tracker.add_time_point({merged(a, b)});
  ASSERT_EQ(joined.size(), 2u);
  for (const TrackPoint& p : joined) {
    EXPECT_EQ(p.state, TrackState::Merged);
    EXPECT_EQ(p.object, 0);
  }
  EXPECT_EQ(tracker.tracks_started(), 2);
  // Split again, listed in the other order: each cell finds its own track.
  const auto split = tracker.add_time_point({b, a});
  ASSERT_EQ(split.size(), 2u);
  EXPECT_EQ(split[0].track_id, 1);
  EXPECT_EQ(split[0].object, 1);  // a
  EXPECT_EQ(split[1].track_id, 2);
  EXPECT_EQ(split[1].object, 0);  // b
  EXPECT_EQ(split[0].state, TrackState::Tracked);
  EXPECT_EQ(split[1].state, TrackState::Tracked);
}

TEST(ObjectTracker, ANewCellGetsANewIdAndAVanishedOneEndsAfterTheGap) {
  TrackingSettings settings;
  settings.max_gap_points = 2;
  ObjectTracker tracker(settings);
  const auto a = cell({0, 0, 5}, {4, 4, 3});
  const auto b = cell({20, 0, 5}, {4, 4, 3});
  const auto c = cell({40, 0, 5}, {4, 4, 3});
  tracker.add_time_point({a, b});
  auto p = tracker.add_time_point({a, b, c});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[2].track_id, 3);
  EXPECT_EQ(p[2].state, TrackState::New);
  EXPECT_EQ(p[2].object, 2);
  // b vanishes: missing twice, then ended, then no longer listed.
  for (int t = 0; t < 2; ++t) {
    p = tracker.add_time_point({c, a});
    ASSERT_EQ(p.size(), 3u);
    EXPECT_EQ(p[1].track_id, 2);
    EXPECT_EQ(p[1].state, TrackState::Missing);
    EXPECT_EQ(p[1].object, -1);
  }
  p = tracker.add_time_point({c, a});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1].state, TrackState::Ended);
  p = tracker.add_time_point({c, a, b});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].track_id, 1);
  EXPECT_EQ(p[1].track_id, 3);
  // b returning after its track ended is a new cell.
  EXPECT_EQ(p[2].track_id, 4);
  EXPECT_EQ(p[2].state, TrackState::New);
}

TEST(ObjectTracker, ACellLeavingTheFieldIsMarked) {
  ObjectTracker tracker;
  auto p = tracker.add_time_point({cell({10, 0, 5}, {4, 4, 3})});
  EXPECT_FALSE(p[0].touches_border);
  p = tracker.add_time_point({cell({11, 0, 5}, {4, 4, 3}, true)});
  EXPECT_TRUE(p[0].touches_border);
  EXPECT_EQ(p[0].state, TrackState::Tracked);
  p = tracker.add_time_point({});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].state, TrackState::Missing);
  EXPECT_TRUE(p[0].touches_border);
}

TEST(ObjectTracker, AFarJumpIsANewCell) {
  ObjectTracker tracker;
  tracker.add_time_point({cell({0, 0, 5}, {4, 4, 3})});
  const auto p = tracker.add_time_point({cell({30, 0, 5}, {4, 4, 3})});
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].state, TrackState::Missing);
  EXPECT_EQ(p[1].state, TrackState::New);
  EXPECT_EQ(p[1].track_id, 2);
}

}  // namespace
}  // namespace pinhole::processing
