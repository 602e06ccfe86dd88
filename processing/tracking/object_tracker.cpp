#include <algorithm>
#include <cmath>

#include "pinhole/processing/object_tracking.hpp"
#include "tracking/min_cost_assignment.hpp"

namespace pinhole::processing {

const char* to_string(TrackState state) {
  switch (state) {
    case TrackState::Tracked:
      return "tracked";
    case TrackState::New:
      return "new";
    case TrackState::Merged:
      return "merged";
    case TrackState::Missing:
      return "missing";
    case TrackState::Ended:
      return "ended";
  }
  return "?";
}

namespace {

using Vec = std::array<double, 3>;

constexpr double kForbidden = 1e9;  // finite: the assignment's potentials need finite costs
constexpr double kUnmatched =
    10.0;  // above any allowed pair's cost, so every allowed pair beats two singles

double distance(const Vec& a, const Vec& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

double equivalent_radius(double volume) {
  return std::cbrt(3.0 * std::max(volume, 1e-12) / (4.0 * M_PI));
}

double box_volume(const Vec& lo, const Vec& hi) {
  return std::max(0.0, hi[0] - lo[0]) * std::max(0.0, hi[1] - lo[1]) * std::max(0.0, hi[2] - lo[2]);
}

// Intersection over union of two boxes; 0 when they are apart.
double box_overlap(const Vec& lo_a, const Vec& hi_a, const Vec& lo_b, const Vec& hi_b) {
  Vec lo{}, hi{};
  for (int i = 0; i < 3; ++i) {
    lo[i] = std::max(lo_a[i], lo_b[i]);
    hi[i] = std::min(hi_a[i], hi_b[i]);
  }
  const double inter = box_volume(lo, hi);
  const double uni = box_volume(lo_a, hi_a) + box_volume(lo_b, hi_b) - inter;
  return uni > 0 ? inter / uni : 0.0;
}

bool inside_box(const Vec& p, const Vec& lo, const Vec& hi) {
  for (int i = 0; i < 3; ++i) {
    if (p[i] < lo[i] || p[i] > hi[i]) return false;
  }
  return true;
}

Vec shifted(const Vec& p, const Vec& by, double times) {
  return {p[0] + times * by[0], p[1] + times * by[1], p[2] + times * by[2]};
}

}  // namespace

ObjectTracker::ObjectTracker(TrackingSettings settings) : settings_(settings) {}

std::vector<TrackPoint> ObjectTracker::add_time_point(
    const std::vector<ObjectMeasurement>& objects) {
  ++points_;
  std::vector<int> alive;
  for (int t = 0; t < static_cast<int>(tracks_.size()); ++t) {
    if (!tracks_[t].ended) alive.push_back(t);
  }
  const int n_tracks = static_cast<int>(alive.size());
  const int n_objects = static_cast<int>(objects.size());
  const int n = n_tracks + n_objects;
  // Rows: tracks, then one "new track" row per object; columns: objects, then
  // one "unmatched" column per track.
  std::vector<std::vector<double>> costs(n, std::vector<double>(n, 0.0));
  for (int r = 0; r < n_tracks; ++r) {
    const Track& track = tracks_[alive[r]];
    const double ahead = 1.0 + track.unmatched_points;
    const Vec centre = shifted(track.centroid, track.velocity, ahead);
    const Vec lo = shifted(track.bbox_min, track.velocity, ahead);
    const Vec hi = shifted(track.bbox_max, track.velocity, ahead);
    const double radius = equivalent_radius(track.volume);
    for (int o = 0; o < n_objects; ++o) {
      const ObjectMeasurement& object = objects[o];
      const double shift = distance(centre, object.centroid_um) / radius;
      const double overlap = box_overlap(lo, hi, object.bbox_min_um, object.bbox_max_um);
      const bool allowed = shift <= settings_.max_shift_radii && overlap > 0.0;
      costs[r][o] = allowed
                        ? shift + (1.0 - overlap) +
                              settings_.volume_weight *
                                  std::abs(std::log(std::max(object.enclosed_volume_um3, 1e-12) /
                                                    track.volume))
                        : kForbidden;
    }
    for (int c = n_objects; c < n; ++c) costs[r][c] = kUnmatched;
  }
  for (int r = n_tracks; r < n; ++r) {
    for (int o = 0; o < n_objects; ++o) costs[r][o] = kUnmatched;
  }
  const std::vector<int> assigned = detail::min_cost_assignment(costs);

  std::vector<int> holder(n_objects, -1);  // the track id each object went to
  std::vector<TrackPoint> out;
  std::vector<int> unmatched;  // indices into tracks_
  for (int r = 0; r < n_tracks; ++r) {
    const int o = assigned[r];
    Track& track = tracks_[alive[r]];
    if (o >= n_objects || costs[r][o] >= kForbidden) {
      unmatched.push_back(alive[r]);
      continue;
    }
    const ObjectMeasurement& object = objects[o];
    const double since = 1.0 + track.unmatched_points;
    for (int i = 0; i < 3; ++i)
      track.velocity[i] = (object.centroid_um[i] - track.centroid[i]) / since;
    track.centroid = object.centroid_um;
    track.bbox_min = object.bbox_min_um;
    track.bbox_max = object.bbox_max_um;
    track.volume = std::max(object.enclosed_volume_um3, 1e-12);
    track.unmatched_points = 0;
    track.gap = 0;
    track.touched_border = object.touches_border;
    holder[o] = track.id;
    out.push_back({track.id, o, TrackState::Tracked, object.touches_border});
  }
  // An object nobody holds that contains the predicted centroids of two or
  // more tracks is touching cells measured as one; so is a held object that
  // contains an unmatched track's.
  std::vector<std::vector<int>> inside(
      n_objects);  // unmatched tracks (indices into tracks_) per object
  for (int t : unmatched) {
    Track& track = tracks_[t];
    const Vec centre = shifted(track.centroid, track.velocity, 1.0 + track.unmatched_points);
    for (int o = 0; o < n_objects; ++o) {
      if (inside_box(centre, objects[o].bbox_min_um, objects[o].bbox_max_um)) {
        inside[o].push_back(t);
        break;
      }
    }
  }
  std::vector<int> merged_into(tracks_.size(), -1);
  for (int o = 0; o < n_objects; ++o) {
    if (holder[o] < 0 && inside[o].size() < 2) continue;
    if (holder[o] < 0) holder[o] = 0;  // claimed by the merge: no new track
    for (int t : inside[o]) merged_into[static_cast<std::size_t>(t)] = o;
  }
  for (int t : unmatched) {
    Track& track = tracks_[t];
    ++track.unmatched_points;
    const int o = merged_into[static_cast<std::size_t>(t)];
    if (o >= 0) {
      out.push_back({track.id, o, TrackState::Merged, objects[o].touches_border});
      continue;
    }
    TrackState state = TrackState::Missing;
    if (++track.gap > settings_.max_gap_points) {
      track.ended = true;
      state = TrackState::Ended;
    }
    out.push_back({track.id, -1, state, track.touched_border});
  }
  for (int o = 0; o < n_objects; ++o) {
    if (holder[o] >= 0) continue;
    const ObjectMeasurement& object = objects[o];
    Track track;
    track.id = static_cast<int>(tracks_.size()) + 1;
    track.centroid = object.centroid_um;
    track.bbox_min = object.bbox_min_um;
    track.bbox_max = object.bbox_max_um;
    track.volume = std::max(object.enclosed_volume_um3, 1e-12);
    track.touched_border = object.touches_border;
    tracks_.push_back(track);
    out.push_back({track.id, o, TrackState::New, object.touches_border});
  }
  std::sort(out.begin(), out.end(),
            [](const TrackPoint& a, const TrackPoint& b) { return a.track_id < b.track_id; });
  return out;
}

}  // namespace pinhole::processing
