#pragma once
// Counter-based random numbers: every draw is a pure function of (key, counter),
// so a plane's noise depends only on what identifies that exposure, never on how
// many planes were rendered before it or in which order.

#include <bit>
#include <cstdint>
#include <string_view>

namespace pinhole::sim {

// SplitMix64's finaliser: a bijective, well-mixing 64-bit hash.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Combines a key with another value (order matters).
constexpr std::uint64_t combine(std::uint64_t key, std::uint64_t value) {
  return mix64(key ^ mix64(value + 0x632BE59BD9B4E019ull));
}

// FNV-1a, for folding names into keys.
constexpr std::uint64_t hash_text(std::string_view text) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (char c : text) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001B3ull;
  return h;
}

namespace detail {
// The 256-layer ziggurat of exp(-x^2/2) (sim/tools/ziggurat_tables.py): layer
// i < 256 is [0, kZigX[i]] x [kZigF[i], kZigF[i+1]]; layer 0 is the base strip,
// whose part beyond kZigX[1] = R stands for the tail.
extern const double kZigX[257];
extern const double kZigF[257];
}  // namespace detail

class CounterRng {
 public:
  explicit CounterRng(std::uint64_t key) : key_(key) {}
  std::uint64_t next_u64() { return mix64(key_ + 0xD1B54A32D192ED03ull * ++counter_); }
  // Uniform in (0, 1): never exactly 0, so log() is safe.
  double uniform() { return (static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53; }
  // Standard normal by Box-Muller (two uniforms, a log and a cosine). The
  // specimen's and the stage's draws use it, so seeded geometry stays as it was.
  double normal();
  // Standard normal by the ziggurat (Marsaglia and Tsang 2000), exact: 98.5 % of
  // draws take one 64-bit value and no transcendental function. The layer comes
  // from bits 0-7, the sign from bit 8, the abscissa from bits 11-63 (disjoint
  // bits, so the layer and the position in it are independent).
  double ziggurat_normal() {
    const std::uint64_t bits = next_u64();
    const unsigned layer = static_cast<unsigned>(bits & 0xFF);
    const double x = (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53 * detail::kZigX[layer];
    if (x < detail::kZigX[layer + 1]) [[likely]] {
      // Bit 8 into the sign bit: a branch here would be mispredicted half the time.
      return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) ^ ((bits & 0x100) << 55));
    }
    return ziggurat_edge(layer, x, (bits & 0x100) != 0);
  }
  // Exact Poisson variate: inversion for small means, PTRS (Hoermann 1993) above.
  long long poisson(double mean);
  // The same for mean < 12 with exp(-mean) precomputed by the caller.
  long long poisson_small(double mean, double exp_minus_mean) {
    // Sequential search of the cumulative distribution: one uniform per draw.
    double p = exp_minus_mean;
    double cumulative = p;
    const double u = uniform();
    long long k = 0;
    while (u > cumulative && k < 1000) {
      ++k;
      p *= mean / static_cast<double>(k);
      cumulative += p;
    }
    return k;
  }
  // Gamma(shape, 1) for shape >= 1 (Marsaglia and Tsang 2000; its normals from
  // the ziggurat).
  double gamma(double shape);

 private:
  // The ziggurat's rare cases: a point of a layer's wedge, or the tail.
  double ziggurat_edge(unsigned layer, double x, bool negative);

  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

}  // namespace pinhole::sim
