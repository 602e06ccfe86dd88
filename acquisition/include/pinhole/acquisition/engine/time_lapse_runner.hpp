#pragma once
// A time-lapse: the plan's stack taken `time.points` times, each starting
// `time.interval_s` after the one before (on the instrument's clock), every
// point measured live as a scan of its own, and the cells of one measured
// channel followed from point to point (processing::ObjectTracker).
//
// Each point is a complete scan in OUT/NAME.points/ (NAME-tNNN.ome.tif and its
// report), so a crash loses at most the point in flight; when the series ends
// the points are joined into OUT/NAME.ome.tif with a T dimension, and
// OUT/NAME.report.json and OUT/NAME.tracks.csv give every track's numbers at
// every point (docs/time-lapse.md). Once the joined stack is written, synced
// and its every plane found in it, the point stacks go (their reports stay),
// so the pixels are on disk once; `pinhole recover` finds either. Between points the stage waits at
// the stack's start (a grid relative to the focus: at the focus, where the engine returns it, so
// every point is anchored at the focus of the series' start).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pinhole/acquisition/engine/scan_runner.hpp"

namespace pinhole::acquisition {

struct TimeLapseOptions {
  ScanOptions scan;  // for every point; out_dir is the series' folder
  // After each point: its number, time and every track's numbers (the
  // report's `points[]` entry with its tracks; the daemon's event).
  std::function<void(const nlohmann::json& point)> on_time_point;
  // Joins the points into one OME-TIFF with a T dimension at the end.
  bool join_stacks = true;
  // Keeps each point's stack beside the joined one (twice the pixel data);
  // otherwise they go once the joined stack is complete and checked.
  bool keep_point_stacks = false;
};

struct TimeLapseResult {
  ScanState state = ScanState::Running;
  std::string reason;
  int points_done = 0;
  std::filesystem::path report_path;
  std::filesystem::path csv_path;
  std::filesystem::path stack_path;  // empty when the points were not joined
  nlohmann::json report;
  std::vector<ScanResult> points;  // without their pixels: outcome and report of each
};

// The channel whose objects are tracked: a chondron plan's cell channel, else
// the first measured one; empty when no channel is measured.
std::string tracked_channel(const ScanPlan& plan);

// The plan of point `index` (0-based): the stack alone, named NAME-tNNN.
ScanPlan time_point_plan(const ScanPlan& plan, int index);
std::filesystem::path time_points_dir(const std::filesystem::path& out_dir, const ScanPlan& plan);

// The disk a series takes at most: every point's stack and the joined one
// beside them until it is checked, and the room the point in flight needs
// (planned_scan_bytes). run_time_lapse refuses a folder without it
// (InsufficientSpace) before the first move.
std::uint64_t planned_time_lapse_bytes(const ScanPlan& plan, double pixel_um);

TimeLapseResult run_time_lapse(const ScanPlan& plan, Instrument& instrument,
                               const TimeLapseOptions& options, ScanControl& control);

}  // namespace pinhole::acquisition
