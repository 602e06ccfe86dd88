// Measurer throughput (voxels/s) on whole stacks held in memory, one thread
// (BM_Measure) and MeasureSettings::threads 1 and 2 (BM_MeasureParallel, the
// slices copied by push() or shared with it): construct, push every slice in
// z order, result(). Per vertex mode and prefilter,
// at the stack's half-maximum iso (fixed, so every mode measures the same surface);
// `auto-iso` adds the estimate (what the demo plan uses).
//   measurer_throughput_bench --benchmark_filter=bead-140
// Stacks: bead-140 (the report's 512 x 512 x 140 8-bit bead), objects-2048
// (2048 x 2048 x 100 16-bit, 32 objects).

#include <benchmark/benchmark.h>

#include <string>

#include "bench_stack.hpp"

namespace {

using pinhole::processing::MeasureSettings;
using pinhole::processing::Prefilter;
using pinhole::processing::VertexMode;

void run(benchmark::State& state, const std::string& stack_name, MeasureSettings settings,
         bool auto_iso, pinhole::bench::Intake intake = pinhole::bench::Intake::Copy) {
  const auto& stack = pinhole::bench::cached_stack(stack_name);
  if (!auto_iso) settings.iso = pinhole::bench::half_max_iso(stack);
  std::size_t objects = 0;
  for (auto _ : state) {
    const auto result = pinhole::bench::measure(stack, settings, {}, intake);
    objects = result.objects.size();
    benchmark::DoNotOptimize(result.objects.data());
  }
  state.counters["voxels/s"] = benchmark::Counter(
      double(stack.voxels()) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["objects"] = double(objects);
}

const bool registered = [] {
  struct Stack {
    const char* name;
    int iterations;  // 0 = let Google Benchmark choose
  };
  for (const Stack stack : {Stack{"bead-140", 0}, Stack{"objects-2048", 1}}) {
    for (VertexMode v : {VertexMode::Exact, VertexMode::Midpoint}) {
      for (Prefilter f : {Prefilter::None, Prefilter::Median2D, Prefilter::Gaussian3D}) {
        MeasureSettings s;
        s.vertices = v;
        s.prefilter = f;
        const std::string name = std::string("BM_Measure/") + stack.name + "/" +
                                 std::string(pinhole::processing::to_string(v)) + "/" +
                                 std::string(pinhole::processing::to_string(f));
        auto* b = benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& st) {
          run(st, stack.name, s, false);
        });
        b->Unit(benchmark::kMillisecond);
        if (stack.iterations) b->Iterations(stack.iterations);
      }
    }
  }
  MeasureSettings raw;  // named modes only, whatever the library's defaults
  raw.vertices = VertexMode::Exact;
  raw.prefilter = Prefilter::None;
  auto* b = benchmark::RegisterBenchmark("BM_Measure/bead-140/exact/none/auto-iso",
                                         [=](benchmark::State& st) {
                                           run(st, "bead-140", raw, true);
                                         });
  b->Unit(benchmark::kMillisecond);
  // Parallel mode against one thread, both in wall time (the CPU time of the
  // pushing thread alone would flatter the parallel runs).
  for (const char* mode : {"none", "gaussian-3d", "auto-iso"}) {
    for (auto intake : {pinhole::bench::Intake::Copy, pinhole::bench::Intake::Shared}) {
      for (int threads : {1, 2}) {
        MeasureSettings s = raw;
        s.threads = threads;
        const bool auto_iso = std::string(mode) == "auto-iso";
        if (std::string(mode) == "gaussian-3d") s.prefilter = Prefilter::Gaussian3D;
        const std::string name = std::string("BM_MeasureParallel/bead-140/exact/") + mode +
                                 (intake == pinhole::bench::Intake::Shared ? "/shared" : "/copied") +
                                 "/threads:" + std::to_string(threads);
        auto* p = benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& st) {
          run(st, "bead-140", s, auto_iso, intake);
        });
        p->Unit(benchmark::kMillisecond)->UseRealTime();
      }
    }
  }
  return true;
}();

}  // namespace
