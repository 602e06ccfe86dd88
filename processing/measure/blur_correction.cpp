#include "measure/blur_correction.hpp"

#include <cmath>
#include <numbers>

#include "measure/slab_measurement.hpp"
#include "runtime/release_storage.hpp"

namespace pinhole::processing::mc {

Roughness Roughness::of_smoothed_noise(double noise_variance, const std::array<double, 3>& voxel_um,
                                       const std::array<double, 3>& sigma_um,
                                       const std::array<double, 3>& blur, double contrast) {
  double var = noise_variance;
  for (int i = 0; i < 3; ++i) var *= voxel_um[i] / (2 * std::sqrt(std::numbers::pi) * sigma_um[i]);
  Roughness r;
  for (int i = 0; i < 3; ++i) r.d[i] = var / (2 * sigma_um[i] * sigma_um[i]);
  r.sigma2 = blur;
  r.sigma2[2] += sigma_um[2] * sigma_um[2];
  r.scale = std::numbers::pi / (contrast * contrast);
  return r;
}

void BlurCorrection::slab_measured(int s, SlabEdges& edges, SliceTable& slices, std::vector<SlabRecord>& slabs) {
  const int depth = slices.depth();
  unpaired_ += edges.inside.unpaired();
  if (s >= 0) {
    auto& list = slices[s].edges_from_upper_slab;
    list.insert(list.end(), edges.lower_slice.begin(), edges.lower_slice.end());
  }
  if (s + 1 < depth) {
    auto& list = slices[s + 1].edges_from_lower_slab;
    list.insert(list.end(), edges.upper_slice.begin(), edges.upper_slice.end());
  }
  for (int k : {s, s + 1}) {
    if (k >= 0 && k < depth && slabs[std::size_t(k)].measured && slabs[std::size_t(k) + 1].measured) {
      pair_edges_in_slice(k, slices, slabs);
    }
  }
  for (int t : {s - 1, s, s + 1}) {
    if (edges_paired(t, slices, slabs)) fold(slabs[std::size_t(t + 1)]);
  }
}

// Once both slabs around slice k are measured: its edges, in name order.
void BlurCorrection::pair_edges_in_slice(int k, SliceTable& slices, std::vector<SlabRecord>& slabs) {
  SliceRecord& rec = slices[k];
  const std::array<double, 3> variance = variance_at(slices.smoothing_variance_z(k));
  auto& below_patches = slabs[std::size_t(k)].patches;      // slab k - 1
  auto& above_patches = slabs[std::size_t(k) + 1].patches;  // slab k
  unpaired_ += pair_slice_edges(
      rec.edges_from_lower_slab, rec.edges_from_upper_slab, [&](const HalfEdge& below, const HalfEdge& above) {
        add_edge_curvature(below_patches[below.patch].second, PatchSums::kUpperSlice, below,
                           above_patches[above.patch].second, PatchSums::kLowerSlice, above, variance);
      });
  runtime::release_storage(rec.edges_from_lower_slab);
  runtime::release_storage(rec.edges_from_upper_slab);
}

// Every edge of slab t has its partner: the slab and the slabs on both sides
// of its real slices are measured (their edges were paired then).
bool BlurCorrection::edges_paired(int t, const SliceTable& slices, const std::vector<SlabRecord>& slabs) {
  const int depth = slices.depth();
  if (t < -1 || t > depth - 1 || !slabs[std::size_t(t + 1)].measured || slabs[std::size_t(t + 1)].folded) {
    return false;
  }
  for (int k : {t, t + 1}) {
    if (k >= 0 && k < depth && !(slabs[std::size_t(k)].measured && slabs[std::size_t(k) + 1].measured)) {
      return false;
    }
  }
  return true;
}

// Folds a slab's tiles (consecutive in key order) into one patch per
// object/background pair, in tile order, with the sum of their corrections:
// the same result whenever it happens.
void BlurCorrection::fold(SlabRecord& slab) const {
  Patches folded;
  std::vector<std::array<double, 2>> corrections;
  // Per folded patch (the slab's ring of one interface): integrals of delta,
  // 2H and the area, for the second-order volume term.
  std::array<double, 3> ring{};
  auto second_order = [&] {
    if (!corrections.empty() && ring[2] > 0) {
      corrections.back()[0] += ring[0] * ring[0] * ring[1] / (3 * ring[2] * ring[2]);
    }
    ring = {};
  };
  for (const auto& [key, sums] : slab.patches) {
    const auto [dv, da] = correction(sums);
    const CurvatureSums c = sums.curvature_total();
    if (folded.empty() || folded.back().first.object != key.object ||
        folded.back().first.background != key.background) {
      second_order();
      folded.emplace_back(PatchKey{key.object, key.background, 0}, sums);
      folded.back().second.curvature = {};
      corrections.push_back({dv, da});
      ring = {c.shift, c.mean_curvature, sums.area};
      continue;
    }
    PatchSums tile = sums;
    tile.curvature = {};
    folded.back().second.merge(tile);
    corrections.back()[0] += dv;
    corrections.back()[1] += da;
    ring[0] += c.shift;
    ring[1] += c.mean_curvature;
    ring[2] += sums.area;
  }
  second_order();
  slab.patches = std::move(folded);
  slab.corrections = std::move(corrections);
  slab.folded = true;
}

// The area term is taken tile by tile as (integral of 2H / area) x (integral
// of delta), so the curvature is local but averaged over a few voxels (a
// per-edge product would square the mesh's noise). Sign: a cavity is concave
// seen from the material, its delta is negative and the correction enlarges it.
std::pair<double, double> BlurCorrection::correction(const PatchSums& patch) const {
  const CurvatureSums c = patch.curvature_total();
  if (!(patch.area > 0)) return {c.shift, 0.0};
  double area = c.mean_curvature / patch.area * c.shift;
  if (roughness_) area -= roughness_->excess(patch);
  const double chord_gap = contract(c.shape, c.chords) / patch.area;
  if (clip_) {
    const ClipOffset::Move m = clip_->move(patch.area, patch.nn[2], c.mean_curvature);
    return {c.shift * m.blur_scale + chord_gap + m.volume, area + m.area};
  }
  return {c.shift + chord_gap, area};
}

}  // namespace pinhole::processing::mc
