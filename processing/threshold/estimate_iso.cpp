#include "pinhole/processing/estimate_iso.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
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
  const std::uint64_t count = std::uint64_t(std::popcount(bits));
  const long row = long(y - 1) * s.width - 1;  // + padded x = sample index
  for (; bits; bits &= bits - 1) {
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

}  // namespace

IsoEstimate estimate_iso(std::span<const SliceView> slices) {
  IsoEstimate est;
  if (slices.empty()) {
    est.note = "no slices";
    return est;
  }
  const int w = slices[0].width, h = slices[0].height, bits = slices[0].bits;
  for (const SliceView& s : slices) {
    if (s.width != w || s.height != h || s.bits != bits || !s.data || (bits != 8 && bits != 16)) {
      throw std::invalid_argument("estimate_iso: slices must share size and bit depth (8 or 16)");
    }
  }
  const std::size_t levels = bits == 8 ? 256 : 65536;
  // The slices as tightly packed samples (a strided view is copied once).
  std::vector<std::vector<std::uint8_t>> packed;
  std::vector<mc::SliceSamples> samples;
  for (const SliceView& s : slices) samples.push_back(tight_samples(s, packed));

  Histogram all(levels, 0);
  for (const mc::SliceSamples& s : samples) add_to_histogram(s, all);
  const std::size_t split = otsu(all);
  est.split = double(split);
  if (split == 0) {
    est.note = "the data has a single grey level: no object to threshold";
    return est;
  }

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
  };
  auto plane_masks = [&](const mc::SliceSamples& s, PlaneMasks& out) {
    mc::SliceMask bright;
    bright.classify(s, double(split));
    std::vector<std::uint64_t> dark(std::size_t(words) * ph, 0);
    for (int y = 1; y <= h; ++y) {
      for (int i = 0; i < words; ++i) dark[std::size_t(y) * words + i] = real[i] & ~bright.row(y)[i];
    }
    out.any_bright.assign(std::size_t(words) * ph, 0);
    out.all_bright.assign(std::size_t(words) * ph, 0);
    std::vector<std::uint64_t> any_dark(static_cast<std::size_t>(words));
    for (int y = 1; y <= h; ++y) {
      dilate_row(bright.row(y - 1), bright.row(y), bright.row(y + 1), words,
                 &out.any_bright[std::size_t(y) * words]);
      dilate_row(&dark[std::size_t(y - 1) * words], &dark[std::size_t(y) * words],
                 &dark[std::size_t(y + 1) * words], words, any_dark.data());
      for (int i = 0; i < words; ++i) {
        out.any_bright[std::size_t(y) * words + i] &= real[i];
        out.all_bright[std::size_t(y) * words + i] = real[i] & ~any_dark[i];
      }
    }
  };
  // plateau: the 3x3x3 neighbourhood (clipped to the stack) all bright;
  // background: none of it bright.
  Histogram plateau_h(levels, 0), background_h(levels, 0), near_h(levels, 0);
  std::uint64_t plateau_n = 0, background_n = 0, near_n = 0;
  const int d = int(samples.size());
  std::vector<PlaneMasks> masks(3);
  for (int z = 0; z < std::min(d, 2); ++z) plane_masks(samples[z], masks[z % 3]);
  for (int z = 0; z < d; ++z) {
    if (z + 1 < d) plane_masks(samples[z + 1], masks[(z + 1) % 3]);
    for (int y = 1; y <= h; ++y) {
      for (int i = 0; i < words; ++i) {
        std::uint64_t deep_in = real[i], far_out = real[i];
        for (int zz = std::max(0, z - 1); zz <= std::min(d - 1, z + 1); ++zz) {
          const std::size_t at = std::size_t(y) * words + i;
          deep_in &= masks[zz % 3].all_bright[at];
          far_out &= ~masks[zz % 3].any_bright[at];
        }
        plateau_n += add_bits_to_histogram(samples[z], y, i, deep_in, plateau_h);
        // Most voxels are background: count the few that are not, and
        // subtract them from the histogram of all voxels below.
        near_n += add_bits_to_histogram(samples[z], y, i, real[i] & ~far_out, near_h);
      }
    }
  }
  for (std::size_t v = 0; v < levels; ++v) background_h[v] = all[v] - near_h[v];
  background_n = std::uint64_t(w) * h * d - near_n;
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
    // 15.87 % quantile of the plateau: one sigma below the centre.
    const std::uint64_t rank = std::uint64_t(0.1587 * double(plateau_n));
    std::uint64_t seen = 0;
    double low = est.plateau;
    for (std::size_t v = 0; v < levels; ++v) {
      seen += plateau_h[v];
      if (seen > rank) {
        low = double(v);
        break;
      }
    }
    const double top = double(levels - 1);
    const double sigma = est.plateau - low;
    est.clipped_mean = top;
    if (sigma > 0 && plateau_h[levels - 1] > 0) {
      const double a = (top - est.plateau) / sigma;
      const double tail = 0.5 * std::erfc(a / std::sqrt(2.0));
      const double density = std::exp(-0.5 * a * a) / std::sqrt(2 * 3.14159265358979323846);
      if (tail > 1e-12) est.clipped_mean = std::max(top, est.plateau + sigma * density / tail);
    }
    double psum = 0;
    for (std::size_t v = 0; v + 1 < levels; ++v) psum += double(v) * double(plateau_h[v]);
    psum += est.clipped_mean * double(plateau_h[levels - 1]);
    est.plateau_mean = psum / double(plateau_n);
  }
  est.background = median(background_h, background_n);
  est.iso = 0.5 * (est.background + est.plateau);
  est.valid = est.plateau > est.background;
  est.plateau_saturated = est.plateau >= double(levels - 1);
  if (est.plateau_saturated) {
    est.note = "more than half of the plateau is saturated: the iso-level reads low";
  }
  return est;
}

std::ostream& operator<<(std::ostream& os, const IsoEstimate& e) {
  os << "IsoEstimate{iso " << e.iso << ", background " << e.background << ", plateau "
     << e.plateau << ", split " << e.split << (e.valid ? "" : ", invalid")
     << (e.plateau_saturated ? ", saturated" : "");
  if (!e.note.empty()) os << ", " << e.note;
  return os << "}";
}

}  // namespace pinhole::processing
