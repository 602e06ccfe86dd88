// Plane render time of the simulated confocal: the 15 µm bead of
// config/hardware/sim.yaml on a 512 x 512 field, one core.
//   sim_render_bench --benchmark_filter=Bead
// BM_BeadPlaneExpected: noise-free expected photons only; BM_BeadPlaneFrame: the
// whole frame (render + Poisson/PMT noise + ADC), as a scan pays per plane;
// BM_BeadPlaneDigitize: the noise and the ADC alone, of one rendered plane.

#include <benchmark/benchmark.h>

#include "pinhole/sim/snapshot.hpp"

namespace {

pinhole::sim::SimInstrument& instrument() {
  static pinhole::sim::SimInstrument sim(pinhole::drivers::ConfigNode::load_file(
      std::string(PINHOLE_SOURCE_DIR) + "/config/hardware/sim.yaml"));
  return sim;
}

void BM_BeadPlaneExpected(benchmark::State& state) {
  auto& sim = instrument();
  const double z = 2.0 + 0.1311 * static_cast<double>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(sim.expected_photons_at(z, {}, {}));
  }
}

void BM_BeadPlaneFrame(benchmark::State& state) {
  auto& detector = dynamic_cast<pinhole::sim::SimDetector&>(instrument().detector());
  const double z = 2.0 + 0.1311 * static_cast<double>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector.snap_at(z, {}));
  }
}

void BM_BeadPlaneDigitize(benchmark::State& state) {
  auto& sim = instrument();
  auto& detector = dynamic_cast<pinhole::sim::SimDetector&>(sim.detector());
  const double z = 2.0 + 0.1311 * static_cast<double>(state.range(0));
  const std::vector<float> expected = sim.expected_photons_at(z, {}, detector.settings());
  std::vector<std::uint8_t> pixels;
  std::uint64_t key = 0;
  for (auto _ : state) {
    detector.model().digitize(expected, detector.settings(), ++key, pixels);
    benchmark::DoNotOptimize(pixels.data());
  }
}

// Planes near the bottom pole, through the middle and near the top.
BENCHMARK(BM_BeadPlaneExpected)->Arg(0)->Arg(55)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BeadPlaneFrame)->Arg(0)->Arg(55)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BeadPlaneDigitize)->Arg(0)->Arg(55)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
