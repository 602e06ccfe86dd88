#pragma once
// A channel's measurement at a level estimated from the slices seen so far,
// for an auto iso that resolves only later (the last slice of a single pass,
// the end of pass 1 of several). Separate from the scan's measurer, so the
// final numbers are the same bits with or without it. Not thread-safe: one
// thread adds frames and does the work.

#include <cstdint>
#include <map>
#include <optional>
#include <set>

#include "pinhole/acquisition/engine/frame_sink.hpp"
#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "pinhole/processing/streaming_measurer.hpp"

namespace pinhole::acquisition {

class ProvisionalMeasurer {
 public:
  // grid: the slices the level comes from (pass 1 of a multi-pass scan, at
  // passes times the step); settings: the channel's, iso auto.
  ProvisionalMeasurer(processing::Grid grid, processing::MeasureSettings settings, int passes);

  // A frame of the channel; frames of other passes are ignored. Cheap: the frame is held.
  void add(const FramePtr& frame);
  std::uint64_t held_bytes() const { return held_bytes_; }
  int slices_seen() const { return static_cast<int>(held_.size()); }
  int slices_planned() const { return grid_.depth; }

  // One step of work (a level estimate, or one slice measured); false when
  // there is nothing to do until more frames come.
  bool step();
  // What is measured so far at the provisional level; empty before a level exists.
  std::optional<processing::MeasurementResult> result() const;

 private:
  bool estimate_due() const;
  void estimate();
  processing::Grid grid_;
  processing::MeasureSettings settings_;
  int passes_;
  std::map<int, FramePtr> held_;  // by index in the level's grid
  std::uint64_t held_bytes_ = 0;
  int estimated_from_ = 0;  // slices the current level was estimated from
  std::optional<double> iso_;
  std::optional<processing::StreamingMeasurer> measurer_;
  std::set<int> pushed_;
};

}  // namespace pinhole::acquisition
