// Streaming per-slice latency at 512 x 512 8-bit: the wall time of each
// StreamingMeasurer::push() of the bead-140 stack, in z order or in the
// dual-pass order (0, 2, 4, ... then 1, 3, ...), one thread. Each iteration
// pushes the whole stack; the counters are percentiles over every push of
// every iteration (p50_us, p99_us, max_us), with thread CPU time beside the
// wall time (cpu_p99_us) because the development machine is shared; in the
// dual-pass order also the CPU p50 and p90 of pass 2's pushes alone. The
// slices are copied by push() or shared with it (push() with an owner, as the
// engine hands over its frames); in the dual-pass order an auto iso comes from
// pass 1 (auto_iso_stride 2), as the engine sets it. `spilled`: the
// measurer has a spill store (processing/slice_store.hpp), so slices that
// wait (pass 1, or every slice for a single pass's auto iso) go to disk and
// come back when a neighbour arrives; a single pass with gaussian-3d and an
// auto iso is then smoothed as it comes (live smoothing), and its last push,
// the max, is what follows the last frame.
// Google Benchmark's own time is the whole stack's.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <vector>

#include "bench_stack.hpp"
#include "pinhole/processing/streaming_measurer.hpp"

namespace {

using pinhole::processing::MeasureSettings;
using pinhole::processing::Prefilter;

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e6 + double(t.tv_nsec) * 1e-3;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
  return v[i];
}

// range(0): 0 = z order, 1 = dual-pass order; range(1): prefilter; range(2): 1 = auto iso;
// range(3): 1 = shared slices; range(4): 1 = a spill store.
void BM_SliceLatency(benchmark::State& state) {
  const auto& stack = pinhole::bench::cached_stack("bead-140");
  MeasureSettings settings;
  settings.prefilter = static_cast<Prefilter>(state.range(1));
  if (state.range(2) == 0) settings.iso = pinhole::bench::half_max_iso(stack);
  if (state.range(2) == 1 && state.range(0) == 1) settings.auto_iso_stride = 2;
  const auto intake = state.range(3) ? pinhole::bench::Intake::Shared : pinhole::bench::Intake::Copy;
  std::vector<int> order;
  if (state.range(0)) {
    order = pinhole::bench::dual_pass_order(stack.grid.depth);
  } else {
    for (int k = 0; k < stack.grid.depth; ++k) order.push_back(k);
  }
  std::vector<double> wall_us, cpu_us;
  std::vector<double> pass2_cpu_us;  // dual-pass order: the pushes that complete slabs
  wall_us.reserve(order.size() * 64);
  cpu_us.reserve(order.size() * 64);
  for (auto _ : state) {
    pinhole::processing::StreamingMeasurer m(
        stack.grid, settings,
        state.range(4) ? pinhole::processing::make_spill_store(std::filesystem::temp_directory_path()) : nullptr);
    for (std::size_t i = 0; i < order.size(); ++i) {
      const int k = order[i];
      const double c0 = thread_cpu_us();
      const auto t0 = std::chrono::steady_clock::now();
      pinhole::bench::push_slice(m, stack, k, intake);
      const auto t1 = std::chrono::steady_clock::now();
      cpu_us.push_back(thread_cpu_us() - c0);
      if (state.range(0) && i >= order.size() / 2) pass2_cpu_us.push_back(cpu_us.back());
      wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    benchmark::DoNotOptimize(m.complete());
  }
  state.counters["p50_us"] = percentile(wall_us, 0.50);
  state.counters["p99_us"] = percentile(wall_us, 0.99);
  state.counters["max_us"] = *std::max_element(wall_us.begin(), wall_us.end());
  state.counters["cpu_p50_us"] = percentile(cpu_us, 0.50);
  state.counters["cpu_p99_us"] = percentile(cpu_us, 0.99);
  state.counters["cpu_max_us"] = *std::max_element(cpu_us.begin(), cpu_us.end());
  if (!pass2_cpu_us.empty()) {
    // A pass-2 push classifies its slice and completes two slabs; pass 1's
    // only classify. The p99 over all pushes is the tail of these.
    state.counters["pass2_cpu_p50_us"] = percentile(pass2_cpu_us, 0.50);
    state.counters["pass2_cpu_p90_us"] = percentile(pass2_cpu_us, 0.90);
  }
  state.counters["pushes"] = double(wall_us.size());
}

BENCHMARK(BM_SliceLatency)
    ->ArgNames({"dual_pass", "prefilter", "auto_iso", "shared", "spilled"})
    ->Args({0, int(Prefilter::None), 0, 0, 0})
    ->Args({1, int(Prefilter::None), 0, 0, 0})
    ->Args({0, int(Prefilter::Median2D), 0, 0, 0})
    ->Args({0, int(Prefilter::Gaussian3D), 0, 0, 0})
    ->Args({0, int(Prefilter::None), 1, 0, 0})
    ->Args({0, int(Prefilter::None), 0, 1, 0})
    ->Args({1, int(Prefilter::None), 0, 1, 0})
    ->Args({1, int(Prefilter::None), 0, 1, 1})
    ->Args({1, int(Prefilter::Gaussian3D), 1, 1, 0})  // the demo's pipeline, as the engine runs it
    ->Args({1, int(Prefilter::Gaussian3D), 1, 1, 1})  // the same, pass 1 spilled (a pass 1 over 256 MiB)
    ->Args({0, int(Prefilter::Gaussian3D), 1, 1, 1})  // a single pass as the engine runs it: smoothed live, max = the last push
    ->Unit(benchmark::kMillisecond);

}  // namespace
