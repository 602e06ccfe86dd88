// The binary measurer's throughput (voxels/s) on the report's 512 x 512 x 140
// bead binarised at its half-maximum iso (a segmentation's 0 / 255 mask),
// against marching cubes on the same mask: construct, push every slice in z
// order, result().
//   binary_measure_bench
// The Crofton and exposed-faces areas come from the same pass (one count of
// crossings, two rules): one run stands for both.

#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "bench_stack.hpp"
#include "pinhole/processing/binary_area.hpp"
#include "pinhole/processing/mask_surface.hpp"

namespace {

using pinhole::bench::BenchStack;
namespace processing = pinhole::processing;

struct Mask {
  processing::Grid grid;
  double step_z_um = 0;
  std::vector<std::vector<std::uint8_t>> planes;
  processing::SliceView view(int k) const {
    return {grid.width, grid.height, 8, planes[k].data(), 0};
  }
};

const Mask& bead_mask() {
  static const Mask mask = [] {
    const BenchStack& stack = pinhole::bench::cached_stack("bead-140");
    const double iso = pinhole::bench::half_max_iso(stack);
    Mask m{stack.grid, stack.z_step_um, {}};
    for (int k = 0; k < stack.grid.depth; ++k) {
      const processing::SliceView v = stack.view(k);
      std::vector<std::uint8_t> plane(static_cast<std::size_t>(v.width) * v.height);
      for (std::size_t i = 0; i < plane.size(); ++i) {
        const double value = v.bits == 16 ? static_cast<const std::uint16_t*>(v.data)[i]
                                          : static_cast<const std::uint8_t*>(v.data)[i];
        plane[i] = value >= iso ? 255 : 0;
      }
      m.planes.push_back(std::move(plane));
    }
    return m;
  }();
  return mask;
}

void rate(benchmark::State& state, const Mask& m, std::size_t objects) {
  state.counters["voxels/s"] = benchmark::Counter(
      double(m.grid.width) * m.grid.height * m.grid.depth * double(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["objects"] = double(objects);
}

void BM_BinaryMeasure(benchmark::State& state) {
  const Mask& m = bead_mask();
  std::size_t objects = 0;
  for (auto _ : state) {
    processing::BinaryMeasurer measurer(m.grid, m.step_z_um, {});
    for (int k = 0; k < m.grid.depth; ++k) measurer.push(k, m.view(k));
    const auto result = measurer.result();
    objects = result.objects.size();
    benchmark::DoNotOptimize(result.objects.data());
  }
  rate(state, m, objects);
}
BENCHMARK(BM_BinaryMeasure)
    ->Name("BM_BinaryMeasure/bead-140-mask/crofton")
    ->Unit(benchmark::kMillisecond);

void BM_MaskMarchingCubes(benchmark::State& state) {
  const Mask& m = bead_mask();
  std::size_t objects = 0;
  for (auto _ : state) {
    processing::MaskSurfaceMeasurer measurer(m.grid, m.step_z_um);
    for (int k = 0; k < m.grid.depth; ++k) measurer.push(k, m.view(k));
    const auto result = measurer.result();
    objects = result.objects.size();
    benchmark::DoNotOptimize(result.objects.data());
  }
  rate(state, m, objects);
}
BENCHMARK(BM_MaskMarchingCubes)
    ->Name("BM_MaskMarchingCubes/bead-140-mask")
    ->Unit(benchmark::kMillisecond);

}  // namespace
