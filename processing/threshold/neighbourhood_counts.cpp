// NeighbourhoodCounts: estimate_iso's plateau and background classes, counted
// as the slices come (estimate_iso.hpp).
//
// The neighbourhood of a voxel is the 3 x 3 in-plane box, reach_z slices up
// and down, clipped to the stack. Its minimum without the voxel is the
// minimum of the voxel's eight in-plane neighbours and of the in-plane 3 x 3
// minimum of the other slices' samples taken at each pixel; its maximum, the
// in-plane 3 x 3 maximum of the slices' per-pixel maximum. So a voxel is
// plateau (every other sample of its box >= the split) exactly when its
// minimum is >= the split, and background (no sample of its box >= the
// split) exactly when its maximum is below it: the classes of any split are
// sums over the two histograms.

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "filters/vector_clones.hpp"
#include "pinhole/processing/estimate_iso.hpp"

namespace pinhole::processing {
namespace {

// acc[i] = min or max(acc[i], p[i]): restrict, so that the compiler
// vectorises them (as one loop over the plane, aliasing unknown, they ran a
// byte at a time: half of count()'s time).
PINHOLE_VECTOR_CLONES
void max_into(std::uint8_t* __restrict acc, const std::uint8_t* __restrict p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) acc[i] = std::max(acc[i], p[i]);
}
PINHOLE_VECTOR_CLONES
void min_into(std::uint8_t* __restrict acc, const std::uint8_t* __restrict p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) acc[i] = std::min(acc[i], p[i]);
}

// out[x] = the smallest (Min) or largest of in[x - 1 .. x + 1], clipped to the row.
template <bool Min>
void across3(const std::uint8_t* __restrict in, std::uint8_t* __restrict out, int w) {
  auto pick = [](std::uint8_t a, std::uint8_t b) { return Min ? std::min(a, b) : std::max(a, b); };
  if (w == 1) {
    out[0] = in[0];
    return;
  }
  out[0] = pick(in[0], in[1]);
  for (int x = 1; x + 1 < w; ++x) out[x] = pick(pick(in[x - 1], in[x]), in[x + 1]);
  out[w - 1] = pick(in[w - 2], in[w - 1]);
}

// The in-plane 3 x 3 minimum or maximum of a slice, clipped to it; row: a
// scratch of 3 rows.
template <bool Min>
void box3(const std::uint8_t* in, std::uint8_t* out, int w, int h, std::vector<std::uint8_t>& row) {
  row.resize(std::size_t(3) * w);
  auto across = [&](int y) { return row.data() + std::size_t(y % 3) * w; };
  auto fold = Min ? min_into : max_into;
  across3<Min>(in, across(0), w);
  for (int y = 0; y < h; ++y) {
    if (y + 1 < h) across3<Min>(in + std::size_t(y + 1) * w, across(y + 1), w);  // (row y - 2's slot)
    std::uint8_t* o = out + std::size_t(y) * w;
    std::copy(across(y), across(y) + w, o);
    if (y > 0) fold(o, across(y - 1), std::size_t(w));
    if (y + 1 < h) fold(o, across(y + 1), std::size_t(w));
  }
}

}  // namespace

NeighbourhoodCounts::NeighbourhoodCounts(int width, int height, int depth, int reach_z)
    : width_(width), height_(height), depth_(depth), reach_(std::max(1, reach_z)) {
  if (width < 1 || height < 1 || depth < 1) throw std::invalid_argument("NeighbourhoodCounts: empty stack");
  const std::size_t n = std::size_t(width) * height;
  planes_.resize(std::size_t(2 * reach_ + 1));
  z_max_.resize(n);
  z_min_.resize(n);
  box_max_.resize(n);
  box_min_.resize(n);
  by_min_.assign(2 * kBins, 0);
  by_max_.assign(2 * kBins, 0);
}

void NeighbourhoodCounts::add(const std::uint8_t* samples, std::shared_ptr<const void> owner) {
  if (added_ >= depth_) throw std::logic_error("NeighbourhoodCounts: more slices than the depth");
  Plane& plane = planes_[std::size_t(added_ % (2 * reach_ + 1))];
  if (owner) {
    plane.samples = samples;
    plane.owner = std::move(owner);
  } else {
    plane.owner.reset();
    plane.copy.resize(std::size_t(width_) * height_);
    std::copy(samples, samples + plane.copy.size(), plane.copy.begin());
    plane.samples = plane.copy.data();
  }
  ++added_;
  // Slice z is counted once slice z + reach is in; at the end, the rest.
  for (; counted_ < depth_ && (counted_ + reach_ < added_ || added_ == depth_); ++counted_) count(counted_);
}

void NeighbourhoodCounts::count(int z) {
  const int w = width_, h = height_, ring = 2 * reach_ + 1;
  const std::size_t n = std::size_t(w) * h;
  const std::uint8_t* self = planes_[std::size_t(z % ring)].samples;
  // Per pixel over the slices of the box: the largest sample, and the
  // smallest of the other slices' (255, which every split is <=, for none).
  std::fill(z_max_.begin(), z_max_.end(), std::uint8_t(0));
  std::fill(z_min_.begin(), z_min_.end(), std::uint8_t(255));
  for (int zz = std::max(0, z - reach_); zz <= std::min(depth_ - 1, z + reach_); ++zz) {
    const std::uint8_t* p = planes_[std::size_t(zz % ring)].samples;
    max_into(z_max_.data(), p, n);
    if (zz != z) min_into(z_min_.data(), p, n);
  }
  box3<false>(z_max_.data(), box_max_.data(), w, h, row_);
  box3<true>(z_min_.data(), box_min_.data(), w, h, row_);
  // The voxel's own slice: its eight in-plane neighbours, the rows above and
  // below across three pixels, and the pixels left and right.
  self_rows_.resize(std::size_t(3) * w);
  auto across = [&](int y) { return self_rows_.data() + std::size_t(y % 3) * w; };
  across3<true>(self, across(0), w);
  std::vector<std::uint8_t>& m = z_min_;  // (its plane is no longer needed)
  for (int y = 0; y < h; ++y) {
    if (y + 1 < h) across3<true>(self + std::size_t(y + 1) * w, across(y + 1), w);
    const std::size_t at = std::size_t(y) * w;
    std::uint8_t* mr = m.data() + at;
    const std::uint8_t* row = self + at;
    std::copy(box_min_.data() + at, box_min_.data() + at + w, mr);
    if (y > 0) min_into(mr, across(y - 1), std::size_t(w));
    if (y + 1 < h) min_into(mr, across(y + 1), std::size_t(w));
    min_into(mr + 1, row, std::size_t(w - 1));  // the left neighbour
    min_into(mr, row + 1, std::size_t(w - 1));  // the right one
  }
  // Even and odd pixels into histograms of their own, summed in classes():
  // neighbouring background voxels mostly fall in the same few bins, and one
  // counter incremented for each waits on its own last store.
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    ++by_min_[unsigned(m[i]) * 256 + self[i]];
    ++by_max_[unsigned(box_max_[i]) * 256 + self[i]];
    ++by_min_[kBins + unsigned(m[i + 1]) * 256 + self[i + 1]];
    ++by_max_[kBins + unsigned(box_max_[i + 1]) * 256 + self[i + 1]];
  }
  for (; i < n; ++i) {
    ++by_min_[unsigned(m[i]) * 256 + self[i]];
    ++by_max_[unsigned(box_max_[i]) * 256 + self[i]];
  }
}

void NeighbourhoodCounts::classes(std::size_t split, std::vector<std::uint64_t>& plateau, std::uint64_t& plateau_n,
                                  std::vector<std::uint64_t>& near, std::uint64_t& near_n) const {
  if (counted_ < depth_) throw std::logic_error("NeighbourhoodCounts: classes before the last slice");
  plateau.assign(256, 0);
  near.assign(256, 0);
  plateau_n = near_n = 0;
  for (std::size_t half : {std::size_t(0), kBins}) {
    for (std::size_t m = std::min<std::size_t>(split, 256); m < 256; ++m) {
      for (std::size_t v = 0; v < 256; ++v) {
        plateau[v] += by_min_[half + m * 256 + v];
        near[v] += by_max_[half + m * 256 + v];
        plateau_n += by_min_[half + m * 256 + v];
        near_n += by_max_[half + m * 256 + v];
      }
    }
  }
}

}  // namespace pinhole::processing
