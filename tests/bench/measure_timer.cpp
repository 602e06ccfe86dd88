// pinhole's side of tests/bench/compare_peers.py: reads a stack into memory
// (not timed), then times complete measurements of it, the way the peers'
// surface extraction is timed:
//   measure_timer STACK [--iso X] [--repeat N] [--threads N] [--intake copy|shared]
// Prints one JSON object: the iso (the stack's half-maximum unless given),
// the first measurement in this process (first_s, cold caches and heap), the
// following ones (warm_s), thread CPU time beside wall time, and the volume
// and area summed over every object (the peers measure one surface for the
// whole stack). A timing covers: constructing the StreamingMeasurer, pushing
// every slice (copy, classification, 2-D labels, polygonisation, surface
// integrals, object joins) and result(). z is uniform (the file's voxel
// size), as the peers get it. --threads sets MeasureSettings::threads (1 by
// default, like the peers); beyond 1 only the wall time means anything.
// --intake shared hands the measurer the slices without a copy (push() with
// an owner), as the peers read the array in place; copy is the default.
// --paired-threads N times each warm run a second time with N threads, the
// two in alternating order (paired_warm_s): on a machine whose speed drifts
// from one second to the next, their ratio is the parallel speed-up, where
// two separate runs would compare two different machines. Beside each
// paired run's thread CPU time (the caller's), paired_warm_process_cpu_s is
// every thread's: minus the caller's, what the pool's workers did (or spun).
// --recommended X,Y,Z times the recommended pipeline instead of the peers'
// raw one: auto iso, gaussian-3d, blur_sigma_um = X,Y,Z (the PSF's sigmas,
// um); --auto-iso-stride N with it (1 by default: the whole stack).
// --paired-spill DIR pairs each warm run, the same way, with one whose auto
// iso holds its slices in a spill store in DIR (processing/slice_store.hpp):
// what the store costs a single-pass scan's measurement after its last frame.
// --settle-ms N measures, untimed, for N ms after the first measurement (both
// kinds in turn when paired), before the warm runs: in a fresh process the
// kernel can run the pool's thread and the caller on one CPU until its load
// balancer parts them, so for the first tens of milliseconds two threads go
// at one thread's speed; pinholed's pool lives for the process.

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "bench_stack.hpp"
#include "pinhole/processing/heap_policy.hpp"

namespace {

double cpu_s(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}
double thread_cpu_s() { return cpu_s(CLOCK_THREAD_CPUTIME_ID); }
// Every thread's: the pool's workers with the caller.
double process_cpu_s() { return cpu_s(CLOCK_PROCESS_CPUTIME_ID); }

void usage(std::FILE* to) {
  std::fprintf(to,
               "usage: measure_timer STACK [--iso X] [--repeat N] [--threads N]"
               " [--paired-threads N] [--intake copy|shared] [--recommended X,Y,Z]"
               " [--auto-iso-stride N] [--paired-spill DIR] [--settle-ms N]\n");
}

// An option's value, all of it a number.
double number(const char* option, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end) {
    throw std::invalid_argument(std::string(option) + " wants a number, got '" + text + "'");
  }
  return v;
}
int whole_number(const char* option, const char* text) {
  const double v = number(option, text);
  if (v != double(int(v))) {
    throw std::invalid_argument(std::string(option) + " wants a whole number, got '" + text +
                                "'");
  }
  return int(v);
}

int run(int argc, char** argv) {
  pinhole::processing::keep_freed_heap_for_reuse();  // as pinhole and pinholed do
  if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    usage(stdout);
    return 0;
  }
  if (argc < 2 || argv[1][0] == '-') {
    usage(stderr);
    return 2;
  }
  if (argc % 2 != 0) {
    std::fprintf(stderr, "measure_timer: %s wants a value\n", argv[argc - 1]);
    return 2;
  }
  std::optional<double> iso;
  int repeat = 5;
  int threads = 1;
  int paired_threads = 0;
  pinhole::bench::Intake intake = pinhole::bench::Intake::Copy;
  std::optional<std::array<double, 3>> recommended_blur;
  int auto_iso_stride = 1;
  std::string spill_dir;
  double settle_ms = 0;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--iso")) iso = number(argv[i], argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeat")) repeat = whole_number(argv[i], argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = whole_number(argv[i], argv[i + 1]);
    else if (!std::strcmp(argv[i], "--recommended")) {
      std::array<double, 3> b{};
      if (std::sscanf(argv[i + 1], "%lf,%lf,%lf", &b[0], &b[1], &b[2]) != 3) {
        std::fprintf(stderr, "measure_timer: --recommended wants X,Y,Z\n");
        return 2;
      }
      recommended_blur = b;
    } else if (!std::strcmp(argv[i], "--auto-iso-stride")) auto_iso_stride = whole_number(argv[i], argv[i + 1]);
    else if (!std::strcmp(argv[i], "--paired-threads")) paired_threads = whole_number(argv[i], argv[i + 1]);
    else if (!std::strcmp(argv[i], "--paired-spill")) spill_dir = argv[i + 1];
    else if (!std::strcmp(argv[i], "--settle-ms")) settle_ms = number(argv[i], argv[i + 1]);
    else if (!std::strcmp(argv[i], "--intake") && !std::strcmp(argv[i + 1], "copy")) intake = pinhole::bench::Intake::Copy;
    else if (!std::strcmp(argv[i], "--intake") && !std::strcmp(argv[i + 1], "shared")) intake = pinhole::bench::Intake::Shared;
    else {
      std::fprintf(stderr, "measure_timer: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  pinhole::bench::BenchStack stack = pinhole::bench::load_stack(argv[1]);
  for (int k = 0; k < stack.grid.depth; ++k) stack.z_um[k] = k * stack.z_step_um;
  // Raw data, like the peers: no prefilter whatever the library's default.
  pinhole::processing::MeasureSettings settings;
  settings.prefilter = pinhole::processing::Prefilter::None;
  settings.iso = iso ? *iso : pinhole::bench::half_max_iso(stack);
  settings.threads = threads;
  if (recommended_blur) {
    settings.prefilter = pinhole::processing::Prefilter::Gaussian3D;
    settings.iso.reset();
    settings.blur_sigma_um = recommended_blur;
    settings.auto_iso_stride = auto_iso_stride;
  }

  nlohmann::json out;
  out["iso"] = settings.iso.value_or(0.0);  // 0: auto (the level is "result_iso")
  out["pipeline"] = recommended_blur ? "recommended" : "raw";
  out["voxels"] = stack.voxels();
  out["threads"] = threads;
  out["intake"] = intake == pinhole::bench::Intake::Copy ? "copy" : "shared";
  // One timed measurement: wall and thread CPU time appended, the result kept.
  struct Timings {
    nlohmann::json wall = nlohmann::json::array(), cpu = nlohmann::json::array(),
                   process_cpu = nlohmann::json::array();
    pinhole::processing::MeasurementResult result;
  };
  auto time_one = [&](const pinhole::processing::MeasureSettings& with, Timings& t, bool spill) {
    const double c0 = thread_cpu_s(), p0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    t.result = pinhole::bench::measure(stack, with, {}, intake,
                                       spill ? pinhole::processing::make_spill_store(spill_dir) : nullptr);
    t.wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    t.cpu.push_back(thread_cpu_s() - c0);
    t.process_cpu.push_back(process_cpu_s() - p0);
  };
  // The volume and area summed over every object (the peers measure one surface).
  auto totals = [](const pinhole::processing::MeasurementResult& r) {
    double volume = 0, area = 0;
    for (const auto& o : r.objects) {
      volume += o.volume_um3;
      area += o.area_um2;
    }
    return std::pair{volume, area};
  };
  pinhole::processing::MeasureSettings paired = settings;
  if (paired_threads > 0) paired.threads = paired_threads;
  const bool spill = !spill_dir.empty();
  Timings main_runs, paired_runs;
  const bool pairing = paired_threads > 0 || spill;
  auto settle = [&] {
    Timings untimed;
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(settle_ms);
    int settled = 0;
    while (std::chrono::steady_clock::now() < until) {
      time_one(settings, untimed, false);
      if (pairing) time_one(paired, untimed, spill);
      ++settled;
    }
    out["settle_ms"] = settle_ms;
    out["settle_runs"] = settled;
  };
  for (int r = 0; r < 1 + repeat; ++r) {
    if (r == 1) settle();
    const bool pair = pairing && r > 0;
    if (pair && r % 2 == 0) time_one(paired, paired_runs, spill);
    time_one(settings, main_runs, false);
    if (pair && r % 2 == 1) time_one(paired, paired_runs, spill);
  }
  const auto& wall = main_runs.wall;
  const auto& cpu = main_runs.cpu;
  const auto [volume, area] = totals(main_runs.result);
  out["first_s"] = wall[0];
  out["first_cpu_s"] = cpu[0];
  out["warm_s"] = nlohmann::json(std::vector<double>(wall.begin() + 1, wall.end()));
  out["warm_cpu_s"] = nlohmann::json(std::vector<double>(cpu.begin() + 1, cpu.end()));
  out["volume_um3"] = volume;
  out["area_um2"] = area;
  out["objects"] = main_runs.result.objects.size();
  out["result_iso"] = main_runs.result.iso;
  if (pairing) {
    const auto [paired_volume, paired_area] = totals(paired_runs.result);
    out["paired_threads"] = paired.threads;
    out["paired_spill"] = spill;
    out["paired_warm_s"] = paired_runs.wall;
    out["paired_warm_cpu_s"] = paired_runs.cpu;
    out["paired_warm_process_cpu_s"] = paired_runs.process_cpu;
    out["paired_volume_um3"] = paired_volume;
    out["paired_area_um2"] = paired_area;
  }
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace

// Bad options, an unreadable stack, a rejected setting: one line, exit 1.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "measure_timer: %s\n", e.what());
    return 1;
  }
}
