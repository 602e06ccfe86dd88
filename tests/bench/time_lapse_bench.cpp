// The shipped time-lapse, config/scans/chondrocyte-osmotic-timelapse.yaml, shortened
// or not to `points`, end to end through acquisition::run_time_lapse on the
// simulated clock, the devices wrapped in timing decorators (timed_devices.hpp).
//
// Counters:
//   device_s      instrument time of the stacks themselves (exposures, moves,
//                 settling), the waits between points left out;
//   in_devices_s  wall time inside the device calls (on the simulator, rendering);
//   overhead_s    wall time of the series minus in_devices_s: the engine, the
//                 sinks it waits for, the point reports, tracking, the joined
//                 stack and the series' report;
//   overhead_pct  overhead_s / device_s;
//   heap_after_first_mb, heap_after_last_mb  C++ heap in use after the first and
//                 the last point (counting_allocator.hpp): what the series keeps;
//   peak_first_mb, peak_last_mb  the heap's high water during the first and the
//                 last point: what measuring one point takes.
// Arg: the number of points (10, 41).

#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "counting_allocator.hpp"
#include "pinhole/acquisition/engine/time_lapse_runner.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "timed_devices.hpp"

namespace {

namespace acq = pinhole::acquisition;
namespace heap = pinhole::bench::heap;
using pinhole::bench::BenchClock;

constexpr double kMiB = 1024.0 * 1024.0;

void BM_TimeLapse(benchmark::State& state) {
  acq::ScanPlan plan = acq::load_plan(std::string(PINHOLE_SOURCE_DIR) +
                                      "/config/scans/chondrocyte-osmotic-timelapse.yaml");
  plan.time->points = static_cast<int>(state.range(0));
  double device_s = 0, in_devices_s = 0, wall_s = 0;
  double heap_first = 0, heap_last = 0, peak_first = 0, peak_last = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto out = std::filesystem::path(PINHOLE_BENCH_DATA) / "time-lapse-out";
    std::filesystem::remove_all(out);
    acq::Instrument instrument = acq::open_instrument_for(plan, acq::default_registry());
    pinhole::bench::DeviceTime t;
    instrument.stage = std::make_unique<pinhole::bench::TimedStage>(std::move(instrument.stage), t);
    instrument.detector =
        std::make_unique<pinhole::bench::TimedDetector>(std::move(instrument.detector), t);
    instrument.light_path =
        std::make_unique<pinhole::bench::TimedLightPath>(std::move(instrument.light_path), t);
    acq::TimeLapseOptions options;
    options.scan.out_dir = out;
    options.on_time_point = [&](const nlohmann::json& point) {
      const int p = point.at("point").get<int>();
      if (p == 1) {
        heap_first = double(heap::live_bytes()) / kMiB;
        peak_first = double(heap::peak_bytes()) / kMiB;
      }
      if (p == plan.time->points) {
        heap_last = double(heap::live_bytes()) / kMiB;
        peak_last = double(heap::peak_bytes()) / kMiB;
      }
      heap::reset_peak();
    };
    acq::ScanControl control;
    heap::reset_peak();
    state.ResumeTiming();

    const auto t0 = BenchClock::now();
    const acq::TimeLapseResult r = acq::run_time_lapse(plan, instrument, options, control);
    const auto t1 = BenchClock::now();

    state.PauseTiming();
    if (r.state != acq::ScanState::Completed) {
      state.SkipWithError(("series did not complete: " + r.reason).c_str());
      break;
    }
    device_s = 0;
    for (const acq::ScanResult& p : r.points)
      device_s += p.outcome.finished_s - p.outcome.started_s;
    in_devices_s = t.seconds();
    wall_s = std::chrono::duration<double>(t1 - t0).count();
    state.ResumeTiming();
  }
  pinhole::bench::report_engine_overhead(state, device_s, wall_s, in_devices_s);
  state.counters["heap_after_first_mb"] = heap_first;
  state.counters["heap_after_last_mb"] = heap_last;
  state.counters["peak_first_mb"] = peak_first;
  state.counters["peak_last_mb"] = peak_last;
}

BENCHMARK(BM_TimeLapse)
    ->ArgName("points")
    ->Arg(10)
    ->Arg(41)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
