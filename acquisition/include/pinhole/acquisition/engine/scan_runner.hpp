#pragma once
// One scan from plan to files: builds the sinks (stack writer, a measurer per
// measured channel, progress), runs the engine, and writes the report beside
// the stack. The CLI and the daemon both run scans through here.

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pinhole/acquisition/engine/engine.hpp"
#include "pinhole/acquisition/engine/live_measurement.hpp"
#include "pinhole/acquisition/engine/measure_sink.hpp"
#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/processing/object_measurement.hpp"

namespace pinhole::acquisition {

struct ScanProgress {
  int frames_done = 0;
  int frames_planned = 0;
  int pass = 0;
  int passes = 1;
  // The last frame's channel and its slice within its pass (0-based) of how many.
  std::string channel;
  int pass_slice = 0;
  int slices_in_pass = 0;
  double scan_time_s = 0.0;  // instrument clock since the scan started
  double eta_s = 0.0;
  // Live enclosed volume of the largest object of the first measured channel, 0 if none yet.
  double live_volume_um3 = 0.0;
  // That channel's auto iso still waits for its level (single pass: the last
  // slice; several: the end of pass 1): live_volume_um3 is no measurement yet.
  bool waiting_for_level = false;
};

// Grid indices p, p + passes, ... below `slices`: how many slices pass `pass` takes.
inline int slices_in_pass(int slices, int passes, int pass) {
  return passes > 0 && pass < slices ? (slices - pass + passes - 1) / passes : 0;
}

// A sink the caller adds beside the built-in ones (e.g. the daemon's latest-frame preview).
struct ExtraSink {
  std::shared_ptr<FrameSink> sink;
  DeliveryPolicy policy = DeliveryPolicy::LatestOnly;
  std::size_t capacity = 1;
};

struct ScanOptions {
  std::filesystem::path out_dir = "out";
  std::vector<ExtraSink> extra_sinks;
  // A lossless sink that takes no frame for this long with its queue full fails the scan.
  double sink_stall_timeout_s = 120.0;
  // The stack is written as BigTIFF when its planned size exceeds this (tests
  // lower it; storage/ome_tiff_writer.hpp).
  std::uint64_t classic_tiff_limit_bytes = kClassicTiffLimitBytes;
  // A multi-pass scan's pass 1 larger than this waits for pass 2 in a spill
  // file in out_dir, not in memory (engine/measure_sink.hpp; tests lower it).
  std::uint64_t multi_pass_held_in_memory_bytes = kMultiPassHeldInMemoryBytes;
  // What the instrument check warned of (engine/instrument_check.hpp): the
  // report's `warnings` lists them first.
  std::vector<std::string> plan_warnings;
  // A multi-pass scan's early result on the coarse grid, the moment pass 0 ends
  // (the report's `coarse`, on_measurement with coarse = true); off, the
  // measurers skip that work.
  bool coarse_results = true;
  std::function<void(const ScanProgress&)> on_progress;
  std::function<void(const std::string& channel, bool coarse,
                     const processing::MeasurementResult& result)>
      on_measurement;
  // Every measured channel's objects while the scan runs (live_measurement.hpp),
  // from a thread of their own; none are measured for it when this is empty.
  std::function<void(const LiveMeasurement&)> on_live;
  LiveOptions live;
};

struct ScanResult {
  EngineOutcome outcome;
  std::filesystem::path stack_path;
  std::filesystem::path report_path;
  nlohmann::json report;
};

// Throws InsufficientSpace (before touching a device) when out_dir cannot take the scan.
ScanResult run_scan(const ScanPlan& plan, Instrument& instrument, const ScanOptions& options,
                    ScanControl& control);

}  // namespace pinhole::acquisition
