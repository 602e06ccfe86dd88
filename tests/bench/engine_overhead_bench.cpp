// A whole simulated scan, end to end, on the simulated clock: the demo plan
// (config/scans/bead-dual-pass.yaml: 512 x 512, 2 x 70 slices, measured live,
// written to OME-TIFF), through acquisition::run_scan as `pinhole scan` runs it.
//
// Counters:
//   device_s     simulated device time: the instrument clock from the scan's
//                start to its end (exposures, moves, settling), what the scan
//                would take on a real microscope;
//   in_devices_s wall time inside the device calls (timed_devices.hpp):
//                on the simulator, rendering;
//   overhead_s   wall time of run_scan minus in_devices_s: the engine, the
//                sinks it waits for (writer, measurers, progress) and the report;
//   overhead_pct overhead_s / device_s;
//   final_lag_ms wall time from the last grab() returning to the final
//                measurement of the channel, seen from outside;
//   report_lag_ms the report's own figure, scan.timings.final_after_last_frame_ms
//                (last frame out of the engine's acquire() to the last final result).
//   live_events  LiveMeasurement callbacks (the daemon's `live` events), when live;
// fixed_iso/0: the plan as written (auto iso); /1: a fixed iso (the stack's half-maximum).
// live/1: live numbers on, as pinholed asks for them (its defaults: 4 a second,
// a provisional level before the auto iso resolves); /0: off, as `pinhole scan`.

#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "bench_stack.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "timed_devices.hpp"

namespace {

namespace acq = pinhole::acquisition;
using pinhole::bench::BenchClock;

void BM_SimulatedScan(benchmark::State& state) {
  acq::ScanPlan plan =
      acq::load_plan(std::string(PINHOLE_SOURCE_DIR) + "/config/scans/bead-dual-pass.yaml");
  if (state.range(0) == 1) {
    plan.channels.front().measure_settings.iso =
        pinhole::bench::half_max_iso(pinhole::bench::cached_stack("bead-140"));
  }
  double device_s = 0, in_devices_s = 0, wall_s = 0, lag_ms = 0, report_lag_ms = -1;
  std::atomic<int> live_events{0};
  for (auto _ : state) {
    state.PauseTiming();
    acq::Instrument instrument = acq::open_instrument_for(plan, acq::default_registry());
    pinhole::bench::DeviceTime t;
    instrument.stage = std::make_unique<pinhole::bench::TimedStage>(std::move(instrument.stage), t);
    instrument.detector =
        std::make_unique<pinhole::bench::TimedDetector>(std::move(instrument.detector), t);
    instrument.light_path =
        std::make_unique<pinhole::bench::TimedLightPath>(std::move(instrument.light_path), t);
    std::atomic<std::int64_t> final_ns{0};
    acq::ScanOptions options;
    options.out_dir = std::filesystem::path(PINHOLE_BENCH_DATA) / "scan-out";
    options.on_measurement = [&](const std::string&, bool coarse,
                                 const pinhole::processing::MeasurementResult&) {
      if (!coarse) final_ns = BenchClock::now().time_since_epoch().count();
    };
    if (state.range(1) == 1) options.on_live = [&](const acq::LiveMeasurement&) { ++live_events; };
    acq::ScanControl control;
    state.ResumeTiming();

    const auto t0 = BenchClock::now();
    const acq::ScanResult r = acq::run_scan(plan, instrument, options, control);
    const auto t1 = BenchClock::now();

    state.PauseTiming();
    if (r.outcome.state != acq::ScanState::Completed) {
      state.SkipWithError(("scan did not complete: " + r.outcome.reason).c_str());
      break;
    }
    device_s = r.outcome.finished_s - r.outcome.started_s;
    in_devices_s = t.seconds();
    wall_s = std::chrono::duration<double>(t1 - t0).count();
    lag_ms = double(final_ns.load() - t.last_grab_ns.load()) * 1e-6;
    const auto& report_lag = r.report["scan"]["timings"]["final_after_last_frame_ms"];
    report_lag_ms = report_lag.is_number() ? report_lag.get<double>() : -1.0;
    state.ResumeTiming();
  }
  pinhole::bench::report_engine_overhead(state, device_s, wall_s, in_devices_s);
  state.counters["final_lag_ms"] = lag_ms;
  state.counters["report_lag_ms"] = report_lag_ms;
  state.counters["live_events"] = live_events.load();
}

BENCHMARK(BM_SimulatedScan)
    ->ArgNames({"fixed_iso", "live"})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
