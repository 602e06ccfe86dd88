#include "pinhole/processing/estimate_iso.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "measure/slice_mask.hpp"
#include "measure/slice_samples.hpp"

namespace pinhole::processing {
namespace {

using Histogram = std::vector<std::uint64_t>;

// A view as tightly packed samples; a strided one is copied into packed.
mc::SliceSamples tight_samples(const SliceView& s, std::vector<std::vector<std::uint8_t>>& packed) {
  mc::SliceSamples out;
  out.width = s.width;
  out.height = s.height;
  out.type = s.bits == 8 ? mc::SliceSamples::Type::U8 : mc::SliceSamples::Type::U16;
  const std::size_t row_bytes = std::size_t(s.width) * (s.bits / 8);
  if (s.row_stride_bytes == 0 || s.row_stride_bytes == row_bytes) {
    out.data = s.data;
    return out;
  }
  std::vector<std::uint8_t>& copy = packed.emplace_back(row_bytes * s.height);
  for (int y = 0; y < s.height; ++y) {
    std::memcpy(copy.data() + row_bytes * y,
                static_cast<const std::uint8_t*>(s.data) + s.row_stride_bytes * y, row_bytes);
  }
  out.data = copy.data();
  return out;
}

template <class T>
void add_to_histogram(const T* v, std::size_t n, Histogram& h) {
  for (std::size_t i = 0; i < n; ++i) ++h[v[i]];
}
// 8-bit samples into four histograms in turn, summed at the end: most voxels
// hold the same few background values, and one counter incremented for each
// waits on its own last store (about 5 cycles a voxel: 80 ms for the bead
// stack, most of an auto iso's resolution).
void add_to_histogram(const std::uint8_t* v, std::size_t n, Histogram& h) {
  std::array<std::array<std::uint32_t, 256>, 4> part{};
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    ++part[0][v[i]];
    ++part[1][v[i + 1]];
    ++part[2][v[i + 2]];
    ++part[3][v[i + 3]];
    if ((i & 0x3fffffff) == 0x3ffffffc) {  // before a 32-bit count can overflow
      for (auto& p : part) {
        for (std::size_t b = 0; b < 256; ++b) h[b] += std::exchange(p[b], 0);
      }
    }
  }
  for (; i < n; ++i) ++h[v[i]];
  for (const auto& p : part) {
    for (std::size_t b = 0; b < 256; ++b) h[b] += p[b];
  }
}
void add_to_histogram(const mc::SliceSamples& s, Histogram& h) {
  const std::size_t n = std::size_t(s.width) * s.height;
  if (s.type == mc::SliceSamples::Type::U8) {
    add_to_histogram(static_cast<const std::uint8_t*>(s.data), n, h);
  } else {
    add_to_histogram(static_cast<const std::uint16_t*>(s.data), n, h);
  }
}

// Counts the samples of padded row y, word i, whose bits are set; returns how many.
std::uint64_t add_bits_to_histogram(const mc::SliceSamples& s, int y, int i, std::uint64_t bits,
                                    Histogram& h) {
  // Counted as they are visited: std::popcount is a library call on the
  // baseline x86-64, which has no popcnt instruction.
  std::uint64_t count = 0;
  const long row = long(y - 1) * s.width - 1;  // + padded x = sample index
  for (; bits; bits &= bits - 1, ++count) {
    const long at = row + long(i) * 64 + std::countr_zero(bits);
    ++h[s.type == mc::SliceSamples::Type::U8 ? static_cast<const std::uint8_t*>(s.data)[at]
                                              : static_cast<const std::uint16_t*>(s.data)[at]];
  }
  return count;
}

// out = the 3x3 dilation of one row of a mask: any bit set among the three
// rows at x - 1, x, x + 1 (bits beyond the words are 0).
void dilate_row(const std::uint64_t* up, const std::uint64_t* mid, const std::uint64_t* down,
                int words, std::uint64_t* out) {
  for (int i = 0; i < words; ++i) {
    const std::uint64_t v = up[i] | mid[i] | down[i];
    const std::uint64_t prev = i > 0 ? (up[i - 1] | mid[i - 1] | down[i - 1]) >> 63 : 0;
    const std::uint64_t next = i + 1 < words ? (up[i + 1] | mid[i + 1] | down[i + 1]) << 63 : 0;
    out[i] = v | (v << 1) | prev | (v >> 1) | next;
  }
}

// out = the dilation of one row by the 3x3 ring without its centre: any bit
// set among the eight neighbours of x.
void dilate_ring(const std::uint64_t* up, const std::uint64_t* mid, const std::uint64_t* down,
                 int words, std::uint64_t* out) {
  for (int i = 0; i < words; ++i) {
    const std::uint64_t ud = up[i] | down[i], all = ud | mid[i];
    const std::uint64_t prev = i > 0 ? (up[i - 1] | mid[i - 1] | down[i - 1]) >> 63 : 0;
    const std::uint64_t next = i + 1 < words ? (up[i + 1] | mid[i + 1] | down[i + 1]) << 63 : 0;
    out[i] = ud | (all << 1) | prev | (all >> 1) | next;
  }
}

double median(const Histogram& h, std::uint64_t total) {
  const std::uint64_t lo_rank = (total - 1) / 2, hi_rank = total / 2;
  std::uint64_t seen = 0;
  double lo = -1;
  for (std::size_t v = 0; v < h.size(); ++v) {
    if (h[v] == 0) continue;
    if (lo < 0 && seen + h[v] > lo_rank) lo = double(v);
    if (seen + h[v] > hi_rank) return 0.5 * (lo + double(v));
    seen += h[v];
  }
  return lo;
}

// The p-quantile of a histogram of integers, interpolated within its bin
// (the bin of v spans [v - 0.5, v + 0.5)).
double quantile(const Histogram& h, std::uint64_t total, double p) {
  const double target = p * double(total);
  double seen = 0;
  for (std::size_t v = 0; v < h.size(); ++v) {
    if (h[v] == 0) continue;
    if (seen + double(h[v]) >= target) return double(v) - 0.5 + (target - seen) / double(h[v]);
    seen += double(h[v]);
  }
  return double(h.size() - 1);
}

// The power p for which X^p of photon-counting data is about symmetric
// (zero skewness to first order): p = 1 - k3 mu / (3 k2^2) for cumulants k2,
// k3 and mean mu. Poisson counts give 2/3 (Anscombe); a photomultiplier whose
// gain per photon is Gamma-distributed with excess noise factor F has
// E[G^2] = F E[G]^2, E[G^3] = F (2F - 1) E[G]^3, so p = 1 - (2F - 1) / (3F):
// 0.611 at the usual F = 1.2.
double symmetrising_power() {
  constexpr double F = 1.2;
  return 1 - (2 * F - 1) / (3 * F);
}

// E[Y^(1/p) | Y >= t] for Y ~ N(m, sd^2), by Simpson's rule over 10 sd above t.
double tail_mean(double m, double sd, double t, double p) {
  const double a = (t - m) / sd;
  const int n = 400;
  const double h = 10.0 / n;
  double num = 0, den = 0;
  for (int i = 0; i <= n; ++i) {
    const double z = a + i * h;
    const double w = (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) * std::exp(-0.5 * z * z);
    num += w * std::pow(std::max(0.0, m + sd * z), 1 / p);
    den += w;
  }
  return num / den;
}

// For a clipped voxel whose neighbours have some other local mean than the
// plateau (a blurred rim): the model X^p ~ N(c, s(c)^2) with the plateau's
// (m, sd), the spread following shot noise (Var X proportional to E X, so
// sd(X^p) ~ E[X]^(p - 1/2)): s(c) = sd (c / m)^((p - 1/2) / p). For a ladder
// of centres c: the mean E[X] and what a clipped voxel holds,
// E[X | X >= top - 0.5].
void build_clip_table(IsoEstimate& est, double m, double sd, double p, double top) {
  const int n = 240;
  const double t = std::pow(top - 0.5, p);
  est.clip_table_local.clear();
  est.clip_table_value.clear();
  for (int j = 0; j <= n; ++j) {
    // centres from 0.2 to 2.5 times the top in X
    const double mu = top * (0.2 + 2.3 * j / n);
    const double c = std::pow(mu, p), s = sd * std::pow(c / m, (p - 0.5) / p);
    // E[X] by Simpson's rule over +-8 s.
    const int k = 320;
    const double hz = 16.0 / k;
    double num = 0, den = 0;
    for (int i = 0; i <= k; ++i) {
      const double z = -8 + i * hz;
      const double w = (i == 0 || i == k ? 1 : (i % 2 ? 4 : 2)) * std::exp(-0.5 * z * z);
      const double y = c + s * z;
      num += w * std::pow(std::max(0.0, y), 1 / p);
      den += w;
    }
    const double local = num / den;
    if (!est.clip_table_local.empty() && local <= double(est.clip_table_local.back())) break;
    est.clip_table_local.push_back(float(local));
    est.clip_table_value.push_back(float(std::max(top, tail_mean(c, s, t, p))));
  }
}

// Otsu: the level t maximising the between-class variance of [0, t) and [t, max].
std::size_t otsu(const Histogram& h) {
  double total = 0, sum = 0;
  for (std::size_t v = 0; v < h.size(); ++v) {
    total += double(h[v]);
    sum += double(v) * double(h[v]);
  }
  double w0 = 0, sum0 = 0, best = -1;
  std::size_t best_t = 0;
  for (std::size_t t = 1; t < h.size(); ++t) {
    w0 += double(h[t - 1]);
    sum0 += double(t - 1) * double(h[t - 1]);
    const double w1 = total - w0;
    if (w0 == 0 || w1 == 0) continue;
    const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      best_t = t;
    }
  }
  return best_t;
}

// Step 1: the Otsu split of every sample, into est; 0 (and est says why)
// when the data has a single grey level.
std::size_t split_of(const Histogram& all, IsoEstimate& est) {
  const std::size_t split = otsu(all);
  est.split = double(split);
  if (split == 0) est.note = "the data has a single grey level: no object to threshold";
  return split;
}

// The level a plateau voxel's neighbourhood must lie above: the split, or,
// when that leaves too few plateau voxels for the bright phase's size (under
// 1 in 32 of the samples at or above the split), the first of split (1 - k/8),
// k = 1..4, that does not, else the lowest of them (the most voxels). It is
// the noise that empties the class then, not the shape: at a few photons a
// plateau voxel falls below the split often enough that hardly any
// neighbourhood of 9 (2 reach + 1) voxels lies wholly above it, and the few
// that do are too few to say where the plateau is. A neighbourhood above a
// lower level is still deep inside (a rim's reaches the background), and the
// voxel's own value stays out of the condition. A class whose mean is below
// the split is no plateau (pure noise, where a lower level only finds more
// noise): then the split stays. plateau_at(level) counts the plateau at a
// level and returns its size and mean.
struct PlateauCount {
  std::uint64_t n = 0;
  double mean = 0;
};
std::size_t plateau_level(std::size_t split, const Histogram& all,
                          const std::function<PlateauCount(std::size_t)>& plateau_at,
                          std::uint64_t plateau_n_at_split) {
  std::uint64_t bright_n = 0;
  for (std::size_t v = split; v < all.size(); ++v) bright_n += all[v];
  const auto enough = [&](std::uint64_t n) { return n * 32 >= bright_n; };
  if (enough(plateau_n_at_split)) return split;
  std::size_t lowest = split;
  std::uint64_t lowest_n = plateau_n_at_split;
  for (int k = 1; k <= 4; ++k) {
    const auto level = std::size_t(std::lround(double(split) * (1 - k / 8.0)));
    if (level < 1) break;
    const PlateauCount c = plateau_at(level);
    if (c.mean < double(split)) continue;
    if (enough(c.n)) return level;
    lowest = level;
    lowest_n = c.n;
  }
  return lowest_n > plateau_n_at_split ? lowest : split;
}

PlateauCount plateau_count(const Histogram& h, std::uint64_t n) {
  double sum = 0;
  for (std::size_t v = 0; v < h.size(); ++v) sum += double(v) * double(h[v]);
  return {n, n ? sum / double(n) : 0.0};
}

void note_plateau_level(IsoEstimate& est, std::size_t split, std::size_t level) {
  if (level == split) return;
  est.note += std::string(est.note.empty() ? "" : "; ") +
              "noisy plateau (few photons): read where its neighbourhood lies above " +
              std::to_string(level) + ", the split " + std::to_string(split) +
              " leaving too few voxels";
}

// Steps 2-4 from the classes: the plateau's histogram and count, and the
// voxels near the bright phase (the background is every other voxel).
void classes_to_estimate(IsoEstimate& est, const Histogram& all, std::size_t split, Histogram& plateau_h,
                         std::uint64_t plateau_n, const Histogram& near_h, std::uint64_t near_n,
                         std::uint64_t voxels) {
  const std::size_t levels = all.size();
  Histogram background_h(levels, 0);
  std::uint64_t background_n = 0;
  for (std::size_t v = 0; v < levels; ++v) background_h[v] = all[v] - near_h[v];
  background_n = voxels - near_n;
  if (plateau_n == 0 || background_n == 0) {
    plateau_h.assign(levels, 0);
    background_h.assign(levels, 0);
    plateau_n = background_n = 0;
    for (std::size_t v = 0; v < levels; ++v) {
      (v >= split ? plateau_h : background_h)[v] = all[v];
      (v >= split ? plateau_n : background_n) += all[v];
    }
    est.note = "objects too thin for a clean plateau; used the Otsu classes";
  }
  est.plateau = median(plateau_h, plateau_n);
  {
    double sum = 0;
    for (std::size_t v = 0; v < levels; ++v) sum += double(v) * double(background_h[v]);
    est.background_mean = sum / double(background_n);
    // The clipped voxels' mean under a model of the plateau's distribution
    // fitted to its unclipped lower part: Y = X^p Gaussian, centre = the
    // median, spread = median - 15.87 % quantile (quantiles interpolated
    // within the histogram's bins; both untouched by the clipping). p is the
    // power that makes photon-counting data symmetric (symmetrising_power()).
    const double top = double(levels - 1);
    est.clipped_mean = top;
    est.clipped_second_moment = top * top;
    const double median_x = quantile(plateau_h, plateau_n, 0.5);
    const double low_x = quantile(plateau_h, plateau_n, 0.158655);
    if (plateau_h[levels - 1] > 0 && median_x > low_x && low_x > 0 && median_x < top - 0.5) {
      const double p = symmetrising_power();
      const double m = std::pow(median_x, p), sd = m - std::pow(low_x, p);
      // Values >= top - 0.5 round to top.
      est.clipped_mean = std::max(top, tail_mean(m, sd, std::pow(top - 0.5, p), p));
      est.clipped_second_moment =
          std::max(top * top, tail_mean(m, sd, std::pow(top - 0.5, p), p / 2));
      build_clip_table(est, m, sd, p, top);
    }
    {
      double bs = 0;
      for (std::size_t v = 0; v < levels; ++v) {
        bs += double(background_h[v]) * (double(v) - est.background_mean) * (double(v) - est.background_mean);
      }
      est.background_variance = bs / double(background_n);
    }
    double psum = 0;
    for (std::size_t v = 0; v + 1 < levels; ++v) psum += double(v) * double(plateau_h[v]);
    psum += est.clipped_mean * double(plateau_h[levels - 1]);
    est.plateau_mean = psum / double(plateau_n);
    // Its variance: clipped voxels as their model (second moment
    // E[X^2 | clipped] from the same model), else the histogram's.
    {
      double s2 = 0;
      for (std::size_t v = 0; v + 1 < levels; ++v) s2 += double(v) * double(v) * double(plateau_h[v]);
      s2 += est.clipped_second_moment * double(plateau_h[levels - 1]);
      est.plateau_variance = std::max(0.0, s2 / double(plateau_n) - est.plateau_mean * est.plateau_mean);
    }
  }
  est.background = median(background_h, background_n);
  est.iso = 0.5 * (est.background + est.plateau);
  est.valid = est.plateau > est.background;
  est.plateau_saturated = est.plateau >= double(levels - 1);
  if (est.plateau_saturated) {
    est.note = "more than half of the plateau is saturated: the iso-level reads low";
  }
}

}  // namespace

IsoEstimate estimate_iso(std::span<const SliceView> slices, int reach_z) {
  return estimate_iso(int(slices.size()), [&](int z) { return ReadSlice{slices[std::size_t(z)], nullptr}; },
                      reach_z);
}

IsoEstimate estimate_iso(const std::vector<std::uint64_t>& counted, const NeighbourhoodCounts& counts) {
  if (counted.size() != 256) throw std::invalid_argument("estimate_iso: neighbourhood counts are of 8-bit slices");
  if (!counts.complete()) throw std::logic_error("estimate_iso: neighbourhood counts before the last slice");
  IsoEstimate est;
  const std::size_t split = split_of(counted, est);
  if (split == 0) return est;
  Histogram plateau_h, near_h;
  std::uint64_t plateau_n = 0, near_n = 0;
  counts.classes(split, plateau_h, plateau_n, near_h, near_n);
  Histogram other_near_h;  // the near class stays the split's
  std::uint64_t other_near_n = 0;
  std::size_t counted_at = split;  // the level plateau_h holds
  const auto plateau_at = [&](std::size_t level) {
    counted_at = level;
    counts.classes(level, plateau_h, plateau_n, other_near_h, other_near_n);
    return plateau_count(plateau_h, plateau_n);
  };
  const std::size_t level = plateau_level(split, counted, plateau_at, plateau_n);
  if (counted_at != level) plateau_at(level);
  classes_to_estimate(est, counted, split, plateau_h, plateau_n, near_h, near_n, counts.voxels());
  note_plateau_level(est, split, level);
  return est;
}

void count_samples(const SliceView& slice, std::vector<std::uint64_t>& histogram) {
  if (slice.bits != 8 && slice.bits != 16) throw std::invalid_argument("count_samples: bits must be 8 or 16");
  const std::size_t levels = slice.bits == 8 ? 256 : 65536;
  if (histogram.empty()) histogram.assign(levels, 0);
  if (histogram.size() != levels) throw std::invalid_argument("count_samples: slices of another bit depth");
  std::vector<std::vector<std::uint8_t>> packed;
  add_to_histogram(tight_samples(slice, packed), histogram);
}

IsoEstimate estimate_iso(int d, const std::function<ReadSlice(int)>& read, int reach_z,
                         const std::vector<std::uint64_t>* counted) {
  IsoEstimate est;
  if (d <= 0) {
    est.note = "no slices";
    return est;
  }
  // A slice as tightly packed samples (a strided view copied), with what
  // keeps it alive; every slice checked against the first.
  struct Loaded {
    ReadSlice slice;
    std::vector<std::vector<std::uint8_t>> packed;
    mc::SliceSamples samples;
  };
  int w = 0, h = 0, bits = 0;
  Histogram all;  // of every sample: the split
  auto load = [&](int z, Loaded& out) {
    out.slice = read(z);
    const SliceView& s = out.slice.view;
    if (bits == 0) w = s.width, h = s.height, bits = s.bits;
    if (s.width != w || s.height != h || s.bits != bits || !s.data || (bits != 8 && bits != 16) ||
        (!all.empty() && all.size() != (bits == 8 ? 256u : 65536u))) {
      throw std::invalid_argument("estimate_iso: slices must share size and bit depth (8 or 16)");
    }
    out.packed.clear();
    out.samples = tight_samples(s, out.packed);
  };
  // With a counted histogram: slice 0, read for the size, kept for the
  // masks' first pass.
  std::optional<Loaded> first;
  if (counted) {
    if (counted->size() != 256 && counted->size() != 65536) {
      throw std::invalid_argument("estimate_iso: a histogram of 256 or 65536 levels");
    }
    all = *counted;
    load(0, first.emplace());
  } else {
    for (int z = 0; z < d; ++z) {
      Loaded l;
      load(z, l);
      if (z == 0) all.assign(bits == 8 ? 256 : 65536, 0);
      add_to_histogram(l.samples, all);
    }
  }
  const std::size_t levels = all.size();
  const std::size_t split = split_of(all, est);
  if (split == 0) return est;

  // Per slice, on bit masks (padded like the measurer's, ring out): bright =
  // value >= split; all_bright = the in-plane 3x3 neighbourhood (clipped to
  // the image) all bright, i.e. no dark pixel in it; any_bright = some pixel
  // of it bright.
  const int pw = w + 2, ph = h + 2;
  const int words = (pw + 63) / 64 + 1;
  std::vector<std::uint64_t> real(std::size_t(words), 0);  // bits 1..w of a real row
  for (int x = 1; x <= w; ++x) real[x >> 6] |= std::uint64_t(1) << (x & 63);
  struct PlaneMasks {
    std::vector<std::uint64_t> all_bright, any_bright;
    std::vector<std::uint64_t> ring_bright;  // the eight neighbours all bright (the pixel itself any)
  };
  auto plane_masks = [&](const mc::SliceSamples& s, PlaneMasks& out, std::size_t level) {
    mc::SliceMask bright;
    bright.classify(s, double(level));
    std::vector<std::uint64_t> dark(std::size_t(words) * ph, 0);
    for (int y = 1; y <= h; ++y) {
      for (int i = 0; i < words; ++i) dark[std::size_t(y) * words + i] = real[i] & ~bright.row(y)[i];
    }
    out.any_bright.assign(std::size_t(words) * ph, 0);
    out.all_bright.assign(std::size_t(words) * ph, 0);
    out.ring_bright.assign(std::size_t(words) * ph, 0);
    std::vector<std::uint64_t> any_dark(static_cast<std::size_t>(words)), ring_dark(any_dark);
    for (int y = 1; y <= h; ++y) {
      dilate_row(bright.row(y - 1), bright.row(y), bright.row(y + 1), words,
                 &out.any_bright[std::size_t(y) * words]);
      dilate_row(&dark[std::size_t(y - 1) * words], &dark[std::size_t(y) * words],
                 &dark[std::size_t(y + 1) * words], words, any_dark.data());
      dilate_ring(&dark[std::size_t(y - 1) * words], &dark[std::size_t(y) * words],
                  &dark[std::size_t(y + 1) * words], words, ring_dark.data());
      for (int i = 0; i < words; ++i) {
        out.ring_bright[std::size_t(y) * words + i] = real[i] & ~ring_dark[i];
        out.any_bright[std::size_t(y) * words + i] &= real[i];
        out.all_bright[std::size_t(y) * words + i] = real[i] & ~any_dark[i];
      }
    }
  };
  // plateau: the 3x3x3 neighbourhood (clipped to the stack) all bright;
  // background: none of it bright. A pass over the slices at a level
  // (bright = at or above it) counts both; with_near false, the plateau alone.
  Histogram plateau_h(levels, 0), near_h(levels, 0);
  std::uint64_t plateau_n = 0, near_n = 0;
  const int r = std::max(1, reach_z), ring = 2 * r + 1;
  std::vector<PlaneMasks> masks(static_cast<std::size_t>(ring));
  // Slices z .. z + r: the masks reach r ahead of the values they select.
  std::vector<Loaded> values(static_cast<std::size_t>(r + 1));
  auto at = [&](int z) -> const mc::SliceSamples& { return values[std::size_t(z % (r + 1))].samples; };
  auto count_classes = [&](std::size_t level, bool with_near) {
    plateau_h.assign(levels, 0);
    plateau_n = 0;
    for (int z = 0; z < std::min(d, r + 1); ++z) {
      if (z == 0 && first) {
        values[0] = std::move(*first);
        first.reset();
      } else {
        load(z, values[std::size_t(z % (r + 1))]);
      }
      plane_masks(at(z), masks[z % ring], level);
    }
    for (int z = 0; z < d; ++z) {
      if (z + r < d) {
        if (z > 0) load(z + r, values[std::size_t((z + r) % (r + 1))]);  // in the place of z - 1
        plane_masks(at(z + r), masks[(z + r) % ring], level);
      }
      for (int y = 1; y <= h; ++y) {
        for (int i = 0; i < words; ++i) {
          std::uint64_t deep_in = real[i], far_out = real[i];
          for (int zz = std::max(0, z - r); zz <= std::min(d - 1, z + r); ++zz) {
            const std::size_t at = std::size_t(y) * words + i;
            // The voxel's own value is not part of the condition: a plateau
            // voxel's noise is then not truncated at the split.
            const PlaneMasks& m = masks[std::size_t(zz % ring)];
            deep_in &= zz == z ? m.ring_bright[at] : m.all_bright[at];
            far_out &= ~m.any_bright[at];
          }
          plateau_n += add_bits_to_histogram(at(z), y, i, deep_in, plateau_h);
          // Most voxels are background: count the few that are not, and
          // subtract them from the histogram of all voxels below.
          if (with_near) near_n += add_bits_to_histogram(at(z), y, i, real[i] & ~far_out, near_h);
        }
      }
    }
    return plateau_n;
  };
  const std::uint64_t at_split = count_classes(split, true);
  std::size_t counted_at = split;  // the level plateau_h holds: a pass over the slices each
  const std::size_t level = plateau_level(
      split, all,
      [&](std::size_t l) {
        counted_at = l;
        return plateau_count(plateau_h, count_classes(l, false));
      },
      at_split);
  if (counted_at != level) count_classes(level, false);
  classes_to_estimate(est, all, split, plateau_h, plateau_n, near_h, near_n, std::uint64_t(w) * h * d);
  note_plateau_level(est, split, level);
  return est;
}

float IsoEstimate::clipped_mean_near(double local_mean) const {
  const std::vector<float>& l = clip_table_local;
  if (l.empty()) return float(clipped_mean);
  if (local_mean <= double(l.front())) return clip_table_value.front();
  if (local_mean >= double(l.back())) return clip_table_value.back();
  const std::size_t j = std::size_t(std::upper_bound(l.begin(), l.end(), float(local_mean)) - l.begin());
  const double f = (local_mean - double(l[j - 1])) / (double(l[j]) - double(l[j - 1]));
  return float(double(clip_table_value[j - 1]) + f * (double(clip_table_value[j]) - double(clip_table_value[j - 1])));
}

namespace {
// Whether a row holds the top of the range: most hold none, and a test of
// fixed-size blocks, which the compiler vectorises, finds that out at a few
// samples a cycle instead of one.
template <class T>
bool reaches(const T* row, int w, T top) {
  constexpr int kBlock = 64;
  int x = 0;
  for (; x + kBlock <= w; x += kBlock) {
    T m = 0;
    for (int i = 0; i < kBlock; ++i) m = std::max(m, row[x + i]);
    if (m == top) return true;
  }
  for (; x < w; ++x) {
    if (row[x] == top) return true;
  }
  return false;
}

template <class T>
ClippedVoxels clipped_voxels_of(const T* v, int w, int h, T top) {
  ClippedVoxels out;
  out.bits = sizeof(T) * 8;
  for (int y = 0; y < h; ++y) {
    const T* row = v + std::size_t(y) * w;
    if (!reaches(row, w, top)) continue;
    for (int x = 0; x < w; ++x) {
      if (row[x] < top) continue;
      out.at.push_back(std::uint32_t(std::size_t(y) * w + x));
      out.first.push_back(std::uint32_t(out.neighbours.size()));
      for (int yy = std::max(0, y - 1); yy <= std::min(h - 1, y + 1); ++yy) {
        for (int xx = std::max(0, x - 1); xx <= std::min(w - 1, x + 1); ++xx) {
          if (xx != x || yy != y) out.neighbours.push_back(v[std::size_t(yy) * w + xx]);
        }
      }
    }
  }
  out.first.push_back(std::uint32_t(out.neighbours.size()));
  return out;
}
}  // namespace

ClippedVoxels clipped_voxels(int bits, const void* samples, int width, int height) {
  if (bits == 8) {
    return clipped_voxels_of(static_cast<const std::uint8_t*>(samples), width, height, std::uint8_t(255));
  }
  return clipped_voxels_of(static_cast<const std::uint16_t*>(samples), width, height, std::uint16_t(65535));
}

std::vector<std::pair<std::uint32_t, float>> restored_clipped(const IsoEstimate& e, const ClippedVoxels& c) {
  // First the plateau's clipped mean for every clipped voxel, then each one's
  // own from the mean of its eight neighbours so restored (an unbiased local
  // mean where the neighbours are plateau; a little high on a rim).
  const float clipped = float(e.clipped_mean);
  const unsigned top = c.bits == 8 ? 255u : 65535u;
  std::vector<std::pair<std::uint32_t, float>> out;
  out.reserve(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    double sum = 0;
    const std::uint32_t n = c.first[i + 1] - c.first[i];
    for (std::uint32_t j = c.first[i]; j < c.first[i + 1]; ++j) {
      const unsigned v = c.neighbours[j];
      sum += double(v < top ? float(v) : clipped);
    }
    out.emplace_back(c.at[i], n ? e.clipped_mean_near(sum / n) : clipped);
  }
  return out;
}

std::vector<std::pair<std::uint32_t, float>> restored_clipped(const IsoEstimate& e, int bits, const void* samples,
                                                              int width, int height) {
  return restored_clipped(e, clipped_voxels(bits, samples, width, height));
}

void restore_clipped(const IsoEstimate& e, int bits, const void* samples, int width, int height,
                     float* out) {
  const std::size_t n = std::size_t(width) * height;
  if (bits == 8) {
    const auto* v = static_cast<const std::uint8_t*>(samples);
    for (std::size_t p = 0; p < n; ++p) out[p] = float(v[p]);
  } else {
    const auto* v = static_cast<const std::uint16_t*>(samples);
    for (std::size_t p = 0; p < n; ++p) out[p] = float(v[p]);
  }
  for (const auto& [at, value] : restored_clipped(e, bits, samples, width, height)) out[at] = value;
}

std::ostream& operator<<(std::ostream& os, const IsoEstimate& e) {
  os << "IsoEstimate{iso " << e.iso << ", background " << e.background << ", plateau "
     << e.plateau << ", split " << e.split << (e.valid ? "" : ", invalid")
     << (e.plateau_saturated ? ", saturated" : "");
  if (!e.note.empty()) os << ", " << e.note;
  return os << "}";
}

}  // namespace pinhole::processing
