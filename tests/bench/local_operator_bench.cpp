// Each local operator (processing/local_operator.hpp) over the whole bead-140
// stack (512 x 512 x 140), slice by slice as `pinhole measure
// --local-operator` and the live measure sink apply it: 8 bit as the stack
// is, and 16 bit (its values times 257). OpenCV on one thread and on its
// default pool. Throughput in voxels/s and bytes/s of input.
//   local_operator_bench --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "bench_stack.hpp"
#include "pinhole/processing/local_operator.hpp"

namespace {

using pinhole::processing::LocalOperator;
using pinhole::processing::LocalOperatorKind;

const std::vector<std::vector<std::uint8_t>>& planes16() {
  static const std::vector<std::vector<std::uint8_t>> planes = [] {
    const auto& stack = pinhole::bench::cached_stack("bead-140");
    std::vector<std::vector<std::uint8_t>> out;
    for (const auto& p : stack.planes) {
      std::vector<std::uint8_t> wide(p.size() * 2);
      auto* v = reinterpret_cast<std::uint16_t*>(wide.data());
      for (std::size_t i = 0; i < p.size(); ++i) v[i] = std::uint16_t(p[i] * 257);
      out.push_back(std::move(wide));
    }
    return out;
  }();
  return planes;
}

// range(0): LocalOperatorKind; range(1): size; range(2): bits; range(3): OpenCV threads (0 = its
// default).
void BM_LocalOperator(benchmark::State& state) {
  const auto& stack = pinhole::bench::cached_stack("bead-140");
  const LocalOperator op{LocalOperatorKind(state.range(0)), int(state.range(1))};
  const int bits = int(state.range(2));
  const auto& planes = bits == 8 ? stack.planes : planes16();
  const int previous = cv::getNumThreads();
  cv::setNumThreads(state.range(3) == 0 ? -1 : int(state.range(3)));
  std::vector<std::uint8_t> out(planes.front().size());
  for (auto _ : state) {
    for (const auto& plane : planes) {
      pinhole::processing::apply_local_operator(
          op,
          pinhole::processing::SliceView{stack.grid.width, stack.grid.height, bits, plane.data(),
                                         0},
          out.data());
      benchmark::DoNotOptimize(out.data());
    }
    benchmark::ClobberMemory();
  }
  cv::setNumThreads(previous);
  state.SetLabel(pinhole::processing::to_string(op) + " " + std::to_string(bits) + " bit");
  state.counters["voxels/s"] = benchmark::Counter(
      double(stack.voxels()) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(stack.voxels()) *
                          (bits / 8));
}

void arguments(benchmark::internal::Benchmark* b) {
  for (int kind = 0; kind <= int(LocalOperatorKind::Closing); ++kind) {
    for (int bits : {8, 16}) {
      for (int threads : {1, 0}) b->Args({kind, 3, bits, threads});
    }
    b->Args({kind, 5, 8, 1});
  }
  b->Args({int(LocalOperatorKind::Median), 7, 16,
           1});  // our 16-bit selection median (OpenCV's stops at 5)
}

BENCHMARK(BM_LocalOperator)
    ->Name("LocalOperator/bead-140")
    ->ArgNames({"op", "size", "bits", "cv_threads"})
    ->Apply(arguments)
    ->Unit(benchmark::kMillisecond);

}  // namespace
