// Dividing cubes on the report's bead (bead-140: 512 x 512 x 140, 8-bit), one
// thread: construct, push every slice in z order, result(), at the stack's
// half-maximum iso, with the smallest cube 1, 1/4 and 1/16 of a voxel edge
// (levels 0, 2, 4). Slices/s, MB/s and voxels/s of CPU time.
//   dividing_cubes_bench --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>

#include <string>

#include "bench_stack.hpp"
#include "pinhole/processing/dividing_cubes.hpp"

namespace {

void run(benchmark::State& state, int levels) {
  const auto& stack = pinhole::bench::cached_stack("bead-140");
  pinhole::processing::DividingCubesSettings settings;
  settings.iso = pinhole::bench::half_max_iso(stack);
  settings.levels = levels;
  std::size_t objects = 0;
  double area = 0;
  for (auto _ : state) {
    pinhole::processing::DividingCubesMeasurer m(stack.grid, settings);
    for (int k = 0; k < stack.grid.depth; ++k) m.push(k, stack.z_um[k], stack.view(k));
    const auto result = m.result();
    objects = result.objects.size();
    area = objects ? result.objects[0].area_um2 : 0;
    benchmark::DoNotOptimize(result.objects.data());
  }
  const double n = double(state.iterations());
  state.counters["slices/s"] =
      benchmark::Counter(stack.grid.depth * n, benchmark::Counter::kIsRate);
  state.counters["MB/s"] =
      benchmark::Counter(double(stack.bytes()) * n / 1e6, benchmark::Counter::kIsRate);
  state.counters["voxels/s"] =
      benchmark::Counter(double(stack.voxels()) * n, benchmark::Counter::kIsRate);
  state.counters["objects"] = double(objects);
  state.counters["area_um2"] = area;
}

const bool registered = [] {
  for (int levels : {0, 2, 4}) {
    const std::string name = "BM_DividingCubes/bead-140/levels:" + std::to_string(levels);
    benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& st) {
      run(st, levels);
    })->Unit(benchmark::kMillisecond);
  }
  return true;
}();

}  // namespace
