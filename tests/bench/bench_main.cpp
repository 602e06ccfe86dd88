// main() of the measurer and engine benchmarks: Google Benchmark's own, after
// the heap policy that pinhole and pinholed start with, so the benchmarks
// time the allocator the product runs on.
#include <benchmark/benchmark.h>

#include "pinhole/processing/heap_policy.hpp"

int main(int argc, char** argv) {
  pinhole::processing::keep_freed_heap_for_reuse();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
