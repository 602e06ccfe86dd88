#pragma once
// Objects followed from one time point of a series to the next, so that each
// cell keeps one track id through the series.
//
// A track is matched to an object of the next point when the object's bounding
// box overlaps the track's (shifted by the track's last displacement, which
// follows a steady drift) and its centroid lies within a fraction of the
// track's size of the predicted centroid. Among all such pairs, the assignment
// of tracks to objects is the one of least total cost (centroid distance
// against size, box overlap, volume ratio), found exactly, so two cells that
// touch are not swapped even when each lies closer to the other's last place
// than a greedy choice would allow. An object no track claims starts a new
// track, unless it holds the predicted centroids of two or more tracks: then
// touching cells were measured as one object, and each of those tracks is
// marked merged with it (no numbers of its own) until they part. A track no
// object claims is kept for a few points (it may be out of the field for a
// moment), then ended.

#include <array>
#include <vector>

#include "pinhole/processing/object_measurement.hpp"

namespace pinhole::processing {

struct TrackingSettings {
  // How far (centroids, in units of the track's equivalent-sphere radius) an
  // object may lie from where the track is predicted.
  double max_shift_radii = 0.75;
  // Weight of |ln(volume ratio)| in the cost: a cell's volume changes little
  // between points, so it separates neighbours of different size.
  double volume_weight = 0.5;
  // Points a track may go unmatched before it ends (merged with a neighbour,
  // or out of the field for a moment).
  int max_gap_points = 2;
};

enum class TrackState {
  Tracked,  // matched to an object of this point
  New,      // its first point
  Merged,   // its cell measured as one object with a touching neighbour's (`object`)
  Missing,  // unmatched, kept for max_gap_points
  Ended,    // unmatched for longer: the track is closed (reported once)
};
const char* to_string(TrackState state);

// One track at one time point.
struct TrackPoint {
  int track_id = 0;  // 1-based, in order of first appearance
  int object = -1;   // index into that point's objects; -1 when missing or ended
  TrackState state = TrackState::Tracked;
  // Its object touches the stack's border (its numbers are partial), or, when
  // unmatched, the last one did: the cell is leaving or has left the field.
  bool touches_border = false;
};

class ObjectTracker {
 public:
  explicit ObjectTracker(TrackingSettings settings = {});

  // The objects of the next time point; returns one entry per track that is
  // alive or ends at this point, in track id order. Every object is in one
  // Tracked or New entry, or in the Merged entries of the tracks it holds.
  std::vector<TrackPoint> add_time_point(const std::vector<ObjectMeasurement>& objects);

  int points() const { return points_; }
  int tracks_started() const { return static_cast<int>(tracks_.size()); }

 private:
  struct Track {
    int id = 0;
    std::array<double, 3> centroid{}, bbox_min{}, bbox_max{};
    std::array<double, 3> velocity{};  // displacement per point, from the last two matches
    double volume = 0;
    int unmatched_points = 0;  // since the last match: how far ahead to predict
    int gap = 0;               // points neither matched nor merged: ends the track
    bool touched_border = false;
    bool ended = false;
  };
  TrackingSettings settings_;
  std::vector<Track> tracks_;
  int points_ = 0;
};

}  // namespace pinhole::processing
