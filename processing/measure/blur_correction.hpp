#pragma once

// Stage E, the blur-bias correction (docs/measurement.md). The half-maximum
// surface sits delta inside the true one, delta = tr(K C) / 2
// (edge_curvature.hpp): the volume reads low by the integral of delta, which
// the mesh's edges give exactly; the area reads low by the integral of
// 2 H delta, taken tile by tile. Each slab's edges are paired with their
// partners, in the slab or in the slabs around it, as those are measured; a
// slab whose edges are all paired is folded to one patch per interface.

#include <array>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "measure/clip_offset.hpp"
#include "measure/mesh_edges.hpp"
#include "measure/slab_record.hpp"
#include "measure/slice_record.hpp"
#include "measure/surface_integrals.hpp"

namespace pinhole::processing::mc {

struct SlabEdges;

// gaussian-3d with auto iso: the area the noise left after smoothing adds to
// a surface element A with normal n, to first order 1/2 A E|grad_t h|^2,
// h = noise / |grad s| its displacement: E|grad_t noise|^2 = sum_i D_i (1 - n_i^2)
// from the smoothed noise's gradient variances D_i, |grad s|^2 =
// C^2 / (2 pi n^T Sigma n) from the contrast C and the blur Sigma. Per tile
// with its sums A n_i^2 (nn).
struct Roughness {
  std::array<double, 3> d{};       // D_i, grey^2 / um^2
  std::array<double, 3> sigma2{};  // Sigma's diagonal, um^2 (prefilter z at its nominal sigma)
  double scale = 0;                // pi / C^2 (the 1/2 and the 2 pi)
  // The term is first order in E|grad_t h|^2: where the noise is so strong
  // that it would take more than kMaxShare of the patch's area (tiny, faint
  // objects, where areas were driven negative), the model does not hold and
  // the excess is held at that share.
  static constexpr double kMaxShare = 0.25;
  double excess(const PatchSums& p) const {
    double grad = 0, normal = 0;
    for (int i = 0; i < 3; ++i) {
      grad += d[i] * (p.area - p.nn[i]);
      normal += sigma2[i] * p.nn[i];
    }
    return std::min(scale * grad * normal / p.area, kMaxShare * p.area);
  }

  // The noise at the iso, of variance `noise_variance`, smoothed by the
  // separable Gaussian of sigma_i (um) on voxels h_i: variance
  // v prod_i h_i / (2 sqrt(pi) sigma_i), its gradient along i that over
  // 2 sigma_i^2. blur: the PSF's and the smoother's lateral variance;
  // contrast: the C the level is built from.
  static Roughness of_smoothed_noise(double noise_variance, const std::array<double, 3>& voxel_um,
                                     const std::array<double, 3>& sigma_um,
                                     const std::array<double, 3>& blur, double contrast);
};

// Half of an edge's curvature to each of its two triangles' patches.
inline void add_edge_curvature(PatchSums& patch_a, int source_a, const HalfEdge& a, PatchSums& patch_b,
                               int source_b, const HalfEdge& b, const std::array<double, 3>& variance) {
  CurvatureSums c = evaluate_edge(a, b, variance);
  c.scale(0.5);
  patch_a.curvature[source_a].add(c);
  patch_b.curvature[source_b].add(c);
}

class BlurCorrection {
 public:
  // variance: the blur covariance's diagonal (um^2, z after axial_scale): the
  // PSF's plus a gaussian-3d prefilter's lateral part; the prefilter's z part
  // varies with the local z spacing and is added per slice (variance_at()).
  explicit BlurCorrection(const std::array<double, 3>& variance) : variance_(variance) {}

  const std::array<double, 3>& variance() const { return variance_; }
  std::array<double, 3> variance_at(double smoothing_z) const {
    std::array<double, 3> v = variance_;
    v[2] += smoothing_z;
    return v;
  }
  void set_roughness(const Roughness& r) { roughness_ = r; }
  // Objects clip: each tile also moves to where the true edge lies.
  void set_clip(const ClipOffset& c) { clip_ = c; }

  // Slab s is measured: its edges to its slices or paired, and the slabs
  // whose edges are then all paired folded.
  void slab_measured(int s, SlabEdges& edges, SliceTable& slices, std::vector<SlabRecord>& slabs);

  // The (volume, area) correction of one patch.
  std::pair<double, double> correction(const PatchSums& patch) const;
  // Mesh edges without a partner (0 when every surface is closed).
  std::size_t unpaired_edges() const { return unpaired_; }

 private:
  void pair_edges_in_slice(int k, SliceTable& slices, std::vector<SlabRecord>& slabs);
  static bool edges_paired(int t, const SliceTable& slices, const std::vector<SlabRecord>& slabs);
  void fold(SlabRecord& slab) const;

  std::array<double, 3> variance_;
  std::optional<Roughness> roughness_;
  std::optional<ClipOffset> clip_;
  std::size_t unpaired_ = 0;
};

}  // namespace pinhole::processing::mc
