#include "pinhole/processing/estimate_iso.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace pinhole::processing {
namespace {

using Histogram = std::vector<std::uint64_t>;

std::uint32_t value_at(const SliceView& s, int x, int y) {
  const std::size_t bytes = s.bits == 8 ? 1 : 2;
  const std::size_t stride = s.row_stride_bytes ? s.row_stride_bytes : s.width * bytes;
  const auto* row = static_cast<const std::uint8_t*>(s.data) + stride * y;
  if (s.bits == 8) return row[x];
  std::uint16_t v;
  std::copy_n(row + 2 * x, 2, reinterpret_cast<std::uint8_t*>(&v));
  return v;
}

// Median of a histogram (mean of the two middle values for an even count).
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
  Histogram all(levels, 0);
  for (const SliceView& s : slices) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) ++all[value_at(s, x, y)];
    }
  }
  const std::size_t split = otsu(all);
  est.split = double(split);
  if (split == 0) {
    est.note = "the data has a single grey level: no object to threshold";
    return est;
  }

  // Stage 2/3: classify every voxel against the split, erode/dilate the bright
  // class over 3x3 in-plane, then combine three consecutive slices.
  const std::size_t n = std::size_t(w) * h;
  auto plane_masks = [&](const SliceView& s, std::vector<std::uint8_t>& all_bright,
                         std::vector<std::uint8_t>& any_bright) {
    std::vector<std::uint8_t> bright(n);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) bright[std::size_t(y) * w + x] = value_at(s, x, y) >= split;
    }
    all_bright.assign(n, 0);
    any_bright.assign(n, 0);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        bool all_b = true, any_b = false;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
            const bool b = bright[std::size_t(yy) * w + xx];
            all_b = all_b && b;
            any_b = any_b || b;
          }
        }
        all_bright[std::size_t(y) * w + x] = all_b;
        any_bright[std::size_t(y) * w + x] = any_b;
      }
    }
  };
  Histogram plateau_h(levels, 0), background_h(levels, 0);
  std::uint64_t plateau_n = 0, background_n = 0;
  const int d = int(slices.size());
  std::vector<std::vector<std::uint8_t>> all_b(d > 0 ? 3 : 0), any_b(3);
  // Rolling window of three slices' masks, indexed by z % 3.
  for (int z = 0; z < std::min(d, 2); ++z) plane_masks(slices[z], all_b[z % 3], any_b[z % 3]);
  for (int z = 0; z < d; ++z) {
    if (z + 1 < d) plane_masks(slices[z + 1], all_b[(z + 1) % 3], any_b[(z + 1) % 3]);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t p = std::size_t(y) * w + x;
        bool deep_in = true, far_out = true;
        for (int dz = -1; dz <= 1; ++dz) {
          const int zz = z + dz;
          if (zz < 0 || zz >= d) continue;
          deep_in = deep_in && all_b[zz % 3][p];
          far_out = far_out && !any_b[zz % 3][p];
        }
        const std::uint32_t v = value_at(slices[z], x, y);
        if (deep_in) {
          ++plateau_h[v];
          ++plateau_n;
        }
        if (far_out) {
          ++background_h[v];
          ++background_n;
        }
      }
    }
  }
  // Fallback: the plain Otsu classes.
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
