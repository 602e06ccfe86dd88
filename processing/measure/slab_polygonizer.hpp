#pragma once

// Polygonisation of one slab: the cubes between two z-adjacent slices.
//
// Input: both slices padded by one background pixel all round (so cube (0, 0)
// spans padded pixels 0..1) as float values plus an in/out mask. For every cube
// with both in- and out-corners the polygoniser
//   1. forms the case index (bit i = corner i is in),
//   2. decides each ambiguous face with join_in_corners(),
//   3. looks the polygons up in the generated case table,
//   4. places the vertices of the crossed edges (exact or midpoint), and
//   5. hands each loop, with its triangles, to the caller.
// Ambiguous side faces (-x, -y) are reported too, so the caller can join
// diagonal voxels exactly where the surface joins them.

#include <array>
#include <cstdint>

#include "measure/case_table.hpp"
#include "measure/cube_geometry.hpp"
#include "measure/face_decider.hpp"
#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::processing::mc {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

struct SlabInput {
  const float* lower = nullptr;  // padded values, row-major, stride = padded_width
  const float* upper = nullptr;
  const std::uint8_t* lower_in = nullptr;  // 1 where value >= iso
  const std::uint8_t* upper_in = nullptr;
  int padded_width = 0, padded_height = 0;
  double x0_um = 0, y0_um = 0;  // physical position of padded pixel (0, 0)
  double pixel_x_um = 1, pixel_y_um = 1;
  double z_lower_um = 0, z_upper_um = 1;
  double iso = 0;
  VertexMode vertices = VertexMode::Exact;
  AmbiguityMode ambiguity = AmbiguityMode::Asymptotic;
};

// One loop of one cube, as handed to the caller.
struct CubeLoop {
  int cube_x = 0, cube_y = 0;  // padded coordinates of corner 0
  const CaseEntry* entry = nullptr;
  int loop = 0;
  // By edge id (valid for crossed edges); id CaseEntry::kLoopCenter holds this
  // loop's centroid when the loop has one.
  const std::array<Vec3, 13>* vertex = nullptr;
};

// on_loop(const CubeLoop&); on_side_face(cube_x, cube_y, face, join_in).
template <class OnLoop, class OnSideFace>
void polygonize_slab(const SlabInput& in, OnLoop&& on_loop, OnSideFace&& on_side_face) {
  const CaseTable& table = CaseTable::instance();
  const int pw = in.padded_width;
  std::array<Vec3, 13> vertex;
  for (int cy = 0; cy + 1 < in.padded_height; ++cy) {
    const std::uint8_t* m0 = in.lower_in + std::size_t(cy) * pw;
    const std::uint8_t* m1 = in.upper_in + std::size_t(cy) * pw;
    for (int cx = 0; cx + 1 < pw; ++cx) {
      // Stage 1: case index.
      const int cube_case = m0[cx] | (m0[cx + 1] << 1) | (m0[cx + 1 + pw] << 2) |
                            (m0[cx + pw] << 3) | (m1[cx] << 4) | (m1[cx + 1] << 5) |
                            (m1[cx + 1 + pw] << 6) | (m1[cx + pw] << 7);
      if (cube_case == 0 || cube_case == 255) continue;

      const std::size_t base = std::size_t(cy) * pw + cx;
      const std::size_t corner_index[8] = {base,      base + 1, base + 1 + pw, base + pw,
                                           base,      base + 1, base + 1 + pw, base + pw};
      double v[8];
      for (int c = 0; c < 8; ++c) {
        v[c] = (c < 4 ? in.lower : in.upper)[corner_index[c]];
      }

      // Stage 2: decisions on the ambiguous faces.
      const std::uint8_t ambiguous = table.ambiguous(cube_case);
      int join_mask = 0;
      for (int f = 0; f < 6; ++f) {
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
      for (int e = 0; e < 12; ++e) {
        if (!((entry.edge_mask >> e) & 1)) continue;
        const int lo = kEdgeCorners[e][0], hi = kEdgeCorners[e][1];
        const double t =
            in.vertices == VertexMode::Exact ? (in.iso - v[lo]) / (v[hi] - v[lo]) : 0.5;
        const int gx = cx + kCornerOffset[lo][0], gy = cy + kCornerOffset[lo][1];
        Vec3 p{in.x0_um + gx * in.pixel_x_um, in.y0_um + gy * in.pixel_y_um,
               kCornerOffset[lo][2] ? in.z_upper_um : in.z_lower_um};
        switch (edge_axis(e)) {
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
      }

      // Stage 5: hand over the loops.
      for (int l = 0; l < entry.loop_count; ++l) {
        if ((entry.loop_has_center >> l) & 1) {
          Vec3 c;
          const int n = entry.loop_begin[l + 1] - entry.loop_begin[l];
          for (int i = entry.loop_begin[l]; i < entry.loop_begin[l + 1]; ++i) {
            const Vec3& p = vertex[entry.loop_edges[i]];
            c.x += p.x;
            c.y += p.y;
            c.z += p.z;
          }
          vertex[CaseEntry::kLoopCenter] = {c.x / n, c.y / n, c.z / n};
        }
        on_loop(CubeLoop{cx, cy, &entry, l, &vertex});
      }
    }
  }
}

}  // namespace pinhole::processing::mc
