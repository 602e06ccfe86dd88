#pragma once

// Polygonisation of one slab: the cubes between two z-adjacent slices.
//
// Input: both slices, read in padded coordinates (one background pixel all
// round, so cube (0, 0) spans padded pixels 0..1), with their in/out masks.
// The cubes with both in- and out-corners are found 64 at a time from the
// masks' words; for each of them the polygoniser
//   1. forms the case index (bit i = corner i is in),
//   2. decides each ambiguous face with join_in_corners(),
//   3. looks the polygons up in the generated case table,
//   4. places the vertices of the crossed edges (exact or midpoint), and
//   5. hands each loop, with its triangles, to the caller.
// Ambiguous side faces (-x, -y) are reported too, so the caller can join
// diagonal voxels exactly where the surface joins them.

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "measure/case_table.hpp"
#include "measure/cube_geometry.hpp"
#include "measure/face_decider.hpp"
#include "measure/slice_mask.hpp"
#include "measure/slice_samples.hpp"
#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::processing::mc {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

struct SlabInput {
  SliceSamples lower, upper;
  const SliceMask* lower_in = nullptr;  // in = value >= iso; the ring is out
  const SliceMask* upper_in = nullptr;
  double x0_um = 0, y0_um = 0;  // physical position of padded pixel (0, 0)
  double pixel_x_um = 1, pixel_y_um = 1;
  double z_lower_um = 0, z_upper_um = 1;
  double iso = 0;
  VertexMode vertices = VertexMode::Exact;
  AmbiguityMode ambiguity = AmbiguityMode::Asymptotic;
  // Also each vertex's derivative in the iso (exact vertices only): a vertex
  // on an edge from p0 (value a) to p1 (value b) moves by (p1 - p0) / (b - a).
  bool level_derivative = false;
};

// One loop of one cube, as handed to the caller.
struct CubeLoop {
  int cube_x = 0, cube_y = 0;  // padded coordinates of corner 0
  const CaseEntry* entry = nullptr;
  int loop = 0;
  // By edge id (valid for crossed edges); id CaseEntry::kLoopCenter holds this
  // loop's centroid when the loop has one.
  const std::array<Vec3, 13>* vertex = nullptr;
  // With SlabInput::level_derivative: d vertex / d iso, by the same ids.
  const std::array<Vec3, 13>* vertex_derivative = nullptr;
};

namespace detail {

// Bits x and x + 1 of a mask row (the spare word makes x + 1 always readable).
inline unsigned pair_bits(const std::uint64_t* row, int x) {
  const int w = x >> 6, b = x & 63;
  std::uint64_t v = row[w] >> b;
  if (b == 63) v |= row[w + 1] << 1;
  return unsigned(v & 3);
}

// The eight corner samples of cube (cx, cy). T is the slices' common sample
// type; T = void (a virtual slice, or two types) reads through
// SliceSamples::at(), as do the cubes that touch the ring.
template <class T>
inline void cube_samples(const SlabInput& in, int cx, int cy, double v[8]) {
  const int pw = in.lower_in->padded_width(), ph = in.lower_in->padded_height();
  if constexpr (!std::is_void_v<T>) {
    if (cx >= 1 && cy >= 1 && cx + 2 < pw && cy + 2 < ph) {
      const int w = in.lower.width;
      const std::size_t i = std::size_t(cy - 1) * w + (cx - 1);
      const T* lo = static_cast<const T*>(in.lower.data) + i;
      const T* up = static_cast<const T*>(in.upper.data) + i;
      v[0] = lo[0], v[1] = lo[1], v[2] = lo[w + 1], v[3] = lo[w];
      v[4] = up[0], v[5] = up[1], v[6] = up[w + 1], v[7] = up[w];
      return;
    }
  }
  for (int c = 0; c < 8; ++c) {
    const int* o = kCornerOffset[c];
    v[c] = (o[2] ? in.upper : in.lower).at(cx + o[0], cy + o[1]);
  }
}

// Edges of a cube's -x face, each with the same edge of the +x face of the
// cube before it in the row (the two faces list their edges in step).
inline constexpr std::pair<int, int> kSharedWithCubeBefore[4] = {
    {kFaceEdges[kFaceMinusX][0], kFaceEdges[kFacePlusX][0]}, {kFaceEdges[kFaceMinusX][1], kFaceEdges[kFacePlusX][1]},
    {kFaceEdges[kFaceMinusX][2], kFaceEdges[kFacePlusX][2]}, {kFaceEdges[kFaceMinusX][3], kFaceEdges[kFacePlusX][3]}};

// Derivative: SlabInput::level_derivative with exact vertices, a template
// parameter so that the usual path carries none of it.
template <class T, bool Derivative, class OnLoop, class OnSideFace>
void polygonize_slab_as(const SlabInput& in, OnLoop& on_loop, OnSideFace& on_side_face) {
  const CaseTable& table = CaseTable::instance();
  const int ph = in.lower_in->padded_height(), words = in.lower_in->words_per_row();
  std::array<Vec3, 13> vertex, dvertex;
  constexpr bool derivative = Derivative;
  // Cube row cy has corners in mask rows cy and cy + 1: only those next to
  // a row with in-pixels can hold a cut cube.
  const SliceMask::Span band = in.lower_in->rows_in().cover(in.upper_in->rows_in());
  for (int cy = std::max(band.first - 1, 0); cy < std::min(band.end, ph - 1); ++cy) {
    const std::uint64_t* l0 = in.lower_in->row(cy);
    const std::uint64_t* l1 = in.lower_in->row(cy + 1);
    const std::uint64_t* u0 = in.upper_in->row(cy);
    const std::uint64_t* u1 = in.upper_in->row(cy + 1);
    // Only the words where some of the four rows has in-bits can hold a cut
    // cube, and the word before them (its bit-63 cube reaches into theirs).
    const SliceMask::Span rows = in.lower_in->span(cy)
                                     .cover(in.lower_in->span(cy + 1))
                                     .cover(in.upper_in->span(cy))
                                     .cover(in.upper_in->span(cy + 1));
    int previous_cx = -2;  // the cube before, in this row, and its cut edges
    unsigned previous_edges = 0;
    for (int w = std::max(rows.first - 1, 0); w < rows.end; ++w) {
      // Cube cx has corners at x = cx, cx + 1 of the four rows: it is cut by
      // the surface when some of those bits are set and not all.
      const std::uint64_t any = l0[w] | l1[w] | u0[w] | u1[w];
      const std::uint64_t all = l0[w] & l1[w] & u0[w] & u1[w];
      const bool last = w + 1 == words;
      const std::uint64_t any_next = last ? 0 : l0[w + 1] | l1[w + 1] | u0[w + 1] | u1[w + 1];
      const std::uint64_t all_next = last ? 0 : l0[w + 1] & l1[w + 1] & u0[w + 1] & u1[w + 1];
      const std::uint64_t cut =
          (any | (any >> 1) | (any_next << 63)) & ~(all & ((all >> 1) | (all_next << 63)));
      for (std::uint64_t m = cut; m; m &= m - 1) {
        const int cx = (w << 6) + std::countr_zero(m);
        // Stage 1: case index.
        const unsigned a = pair_bits(l0, cx), b = pair_bits(l1, cx);
        const unsigned c = pair_bits(u0, cx), d = pair_bits(u1, cx);
        const int cube_case = int(a | ((b & 2) << 1) | ((b & 1) << 3) | (c << 4) | ((d & 2) << 5) |
                                  ((d & 1) << 7));
        double v[8];
        cube_samples<T>(in, cx, cy, v);

        // Stage 2: decisions on the ambiguous faces.
        const std::uint8_t ambiguous = table.ambiguous(cube_case);
        int join_mask = 0;
        for (int f = 0; ambiguous >> f; ++f) {
          if (!((ambiguous >> f) & 1)) continue;
          const int* fc = kFaceCorners[f];
          const bool first_in = (cube_case >> fc[0]) & 1;
          const int p = first_in ? fc[0] : fc[1], q = first_in ? fc[2] : fc[3];
          const int r = first_in ? fc[1] : fc[0], s = first_in ? fc[3] : fc[2];
          const bool join = join_in_corners(v[p], v[q], v[r], v[s], in.iso, in.ambiguity);
          if (join) join_mask |= 1 << f;
          if (f == kFaceMinusX || f == kFaceMinusY) on_side_face(cx, cy, f, join);
        }

        // Stage 3: polygons.
        const CaseEntry& entry = table.entry(cube_case, join_mask);

        // Stage 4: vertices. Computed from the edge's own corners in a fixed
        // (low -> high) direction, so every cube sharing an edge gets the same bits.
        // The -x face's edges are the +x face's of the cube before, when that
        // was the last one: their vertices are in `vertex` still.
        unsigned to_compute = entry.edge_mask;
        if (cx == previous_cx + 1) {
          for (const auto& [e, before] : kSharedWithCubeBefore) {
            if (((to_compute >> e) & 1) && ((previous_edges >> before) & 1)) {
              vertex[e] = vertex[before];
              if constexpr (derivative) dvertex[e] = dvertex[before];
              to_compute &= ~(1u << e);
            }
          }
        }
        previous_cx = cx;
        previous_edges = entry.edge_mask;
        // The corners' coordinates, as each edge's would compute them.
        const double corner_x[2] = {in.x0_um + cx * in.pixel_x_um,
                                    in.x0_um + (cx + 1) * in.pixel_x_um};
        const double corner_y[2] = {in.y0_um + cy * in.pixel_y_um,
                                    in.y0_um + (cy + 1) * in.pixel_y_um};
        for (unsigned edges = to_compute; edges; edges &= edges - 1) {
          const int e = std::countr_zero(edges);
          const int lo = kEdgeCorners[e][0], hi = kEdgeCorners[e][1];
          const double t =
              in.vertices == VertexMode::Exact ? (in.iso - v[lo]) / (v[hi] - v[lo]) : 0.5;
          const int* o = kCornerOffset[lo];
          const int gx = cx + o[0], gy = cy + o[1];
          Vec3 p{corner_x[o[0]], corner_y[o[1]], o[2] ? in.z_upper_um : in.z_lower_um};
          const int axis = kEdgeAxis[e];
          switch (axis) {
            case 0:
              p.x = in.x0_um + (gx + t) * in.pixel_x_um;
              break;
            case 1:
              p.y = in.y0_um + (gy + t) * in.pixel_y_um;
              break;
            default:
              p.z = in.z_lower_um + t * (in.z_upper_um - in.z_lower_um);
              break;
          }
          vertex[e] = p;
          if constexpr (derivative) {
            const double length = axis == 0 ? in.pixel_x_um : axis == 1 ? in.pixel_y_um : in.z_upper_um - in.z_lower_um;
            const double dp = length / (v[hi] - v[lo]);
            dvertex[e] = {axis == 0 ? dp : 0.0, axis == 1 ? dp : 0.0, axis == 2 ? dp : 0.0};
          }
        }

        // Stage 5: hand over the loops.
        for (int l = 0; l < entry.loop_count; ++l) {
          if ((entry.loop_has_center >> l) & 1) {
            // The centre is the mean of the loop's vertices, and moves with their mean.
            auto set_loop_mean = [&](std::array<Vec3, 13>& v) {
              Vec3 sum;
              const int n = entry.loop_begin[l + 1] - entry.loop_begin[l];
              for (int i = entry.loop_begin[l]; i < entry.loop_begin[l + 1]; ++i) {
                const Vec3& p = v[entry.loop_edges[i]];
                sum.x += p.x;
                sum.y += p.y;
                sum.z += p.z;
              }
              v[CaseEntry::kLoopCenter] = {sum.x / n, sum.y / n, sum.z / n};
            };
            set_loop_mean(vertex);
            if constexpr (derivative) set_loop_mean(dvertex);
          }
          on_loop(CubeLoop{cx, cy, &entry, l, &vertex, derivative ? &dvertex : nullptr});
        }
      }
    }
  }
}

}  // namespace detail

// on_loop(const CubeLoop&); on_side_face(cube_x, cube_y, face, join_in).
// Cubes come in raster order (cy, then cx), as the patch sums expect.
template <class OnLoop, class OnSideFace>
void polygonize_slab(const SlabInput& in, OnLoop&& on_loop, OnSideFace&& on_side_face) {
  if (!in.lower_in->any() && !in.upper_in->any()) return;
  const bool typed = !in.lower.is_virtual() && !in.upper.is_virtual() &&
                     in.lower.type == in.upper.type;
  using Type = SliceSamples::Type;
  auto as = [&]<class T>() {
    if (in.level_derivative && in.vertices == VertexMode::Exact) {
      detail::polygonize_slab_as<T, true>(in, on_loop, on_side_face);
    } else {
      detail::polygonize_slab_as<T, false>(in, on_loop, on_side_face);
    }
  };
  if (typed && in.lower.type == Type::U8) {
    as.template operator()<std::uint8_t>();
  } else if (typed && in.lower.type == Type::U16) {
    as.template operator()<std::uint16_t>();
  } else if (typed) {
    as.template operator()<float>();
  } else {
    as.template operator()<void>();
  }
}

}  // namespace pinhole::processing::mc
