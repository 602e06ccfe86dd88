// Peak heap memory of the measurer beyond its input, against the slice count:
// the same 15 um bead and 18.35 um z range sampled by 70, 140 and 1000 slices
// of 512 x 512 8-bit (bead-70, bead-140, bead-1000). The input stays in the
// benchmark's own buffers (allocated before the baseline), so peak_MB is what
// the measurer allocates while it is pushed the whole stack and gives its
// result, counted exactly by counting_allocator.cpp. Fixed (half-maximum)
// iso as in a plan with a number, and auto iso as in the demo plan; slices
// copied by push() or shared with it (as the engine hands over its frames:
// then what an auto iso holds is the input itself, not a copy of it), and
// auto iso with the held slices in a spill store (`/spilled`: as a
// single-pass scan runs it; the store's file is on disk, not counted). And
// the dual-pass order (0, 2, 4, ... then 1, 3, ...; auto iso from pass 1),
// where pass 1 waits for pass 2: in memory, or in a spill store. And the
// pipeline of the example plans (`/blur-known/spilled`: gaussian-3d, auto iso,
// the blur known, a spill store), whose level also takes the step pass.

#include <benchmark/benchmark.h>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_stack.hpp"
#include "counting_allocator.hpp"

namespace {

using pinhole::processing::MeasureSettings;
using pinhole::processing::Prefilter;
namespace heap = pinhole::bench::heap;

// The blur `blur_correction: psf` gives the bench plans' Texas Red channel
// (a scan report's settings.blur_sigma_um): with it the auto iso also runs
// the step pass and the per-object levels, as every example plan does.
constexpr std::array<double, 3> kPlanBlurSigmaUm{0.0868, 0.0868, 0.2468};

void run(benchmark::State& state, const std::string& stack_name, Prefilter prefilter,
         bool auto_iso, pinhole::bench::Intake intake, bool spilled = false, bool dual_pass = false,
         bool blur_known = false) {
  const auto& stack = pinhole::bench::cached_stack(stack_name);
  MeasureSettings settings;
  settings.prefilter = prefilter;
  if (blur_known) settings.blur_sigma_um = kPlanBlurSigmaUm;
  if (!auto_iso) settings.iso = pinhole::bench::half_max_iso(stack);
  if (auto_iso && dual_pass) settings.auto_iso_stride = 2;
  const std::vector<int> order = dual_pass ? pinhole::bench::dual_pass_order(stack.grid.depth) : std::vector<int>{};
  double peak_mb = 0;
  double allocations = 0;
  // What a process keeps for every measurer (the labeller's thread-local
  // scratch, the parallel mode's buffer reserves; the case tables, 1.15 MB,
  // until they became the library's data) is not any one measurer's: built
  // before the first baseline.
  static const bool process_state_built = [&] {
    pinhole::bench::measure(stack, settings, {}, intake);
    return true;
  }();
  (void)process_state_built;
  for (auto _ : state) {
    heap::reset_peak();
    const std::size_t baseline = heap::live_bytes();
    const std::size_t calls = heap::allocations();
    {
      const auto result = pinhole::bench::measure(
          stack, settings, order, intake,
          spilled ? pinhole::processing::make_spill_store(std::filesystem::temp_directory_path()) : nullptr);
      benchmark::DoNotOptimize(result.objects.data());
    }
    peak_mb = double(heap::peak_bytes() - baseline) / (1024.0 * 1024.0);
    allocations = double(heap::allocations() - calls);
  }
  state.counters["peak_MB"] = peak_mb;
  state.counters["input_MB"] = double(stack.bytes()) / (1024.0 * 1024.0);
  state.counters["allocs/slice"] = allocations / stack.grid.depth;
}

const bool registered = [] {
  for (const char* stack : {"bead-70", "bead-140", "bead-1000"}) {
    for (Prefilter f : {Prefilter::None, Prefilter::Median2D, Prefilter::Gaussian3D}) {
      for (bool auto_iso : {false, true}) {
        for (auto intake : {pinhole::bench::Intake::Copy, pinhole::bench::Intake::Shared}) {
          const std::string name = std::string("BM_MeasurerMemory/") + stack + "/" +
                                   std::string(pinhole::processing::to_string(f)) +
                                   (auto_iso ? "/auto-iso" : "/fixed-iso") +
                                   (intake == pinhole::bench::Intake::Shared ? "/shared" : "/copied");
          benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& st) {
            run(st, stack, f, auto_iso, intake);
          })->Unit(benchmark::kMillisecond)->Iterations(1);
        }
      }
      const std::string spilled = std::string("BM_MeasurerMemory/") + stack + "/" +
                                  std::string(pinhole::processing::to_string(f)) + "/auto-iso/spilled";
      benchmark::RegisterBenchmark(spilled.c_str(), [=](benchmark::State& st) {
        run(st, stack, f, true, pinhole::bench::Intake::Shared, true);
      })->Unit(benchmark::kMillisecond)->Iterations(1);
      if (f == Prefilter::Gaussian3D) {
        const std::string plan = std::string("BM_MeasurerMemory/") + stack + "/gaussian-3d/auto-iso/blur-known/spilled";
        benchmark::RegisterBenchmark(plan.c_str(), [=](benchmark::State& st) {
          run(st, stack, f, true, pinhole::bench::Intake::Shared, true, false, true);
        })->Unit(benchmark::kMillisecond)->Iterations(1);
      }
      for (bool spill : {false, true}) {
        const std::string dual = std::string("BM_MeasurerMemory/") + stack + "/" +
                                 std::string(pinhole::processing::to_string(f)) + "/auto-iso/shared/dual-pass" +
                                 (spill ? "/spilled" : "");
        benchmark::RegisterBenchmark(dual.c_str(), [=](benchmark::State& st) {
          run(st, stack, f, true, pinhole::bench::Intake::Shared, spill, true);
        })->Unit(benchmark::kMillisecond)->Iterations(1);
      }
    }
  }
  return true;
}();

}  // namespace
