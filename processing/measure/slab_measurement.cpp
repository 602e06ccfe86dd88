#include "measure/slab_measurement.hpp"

#include <algorithm>

#include "measure/blur_correction.hpp"
#include "measure/label_forest.hpp"

namespace pinhole::processing::mc {

namespace {

// Global vertex names (mesh_edges.hpp): a grid edge, or a loop centre.
std::uint64_t vertex_name(const SlabContext& c, int s, const CubeLoop& loop, int id) {
  const std::uint64_t pw = std::uint64_t(c.padded_width), ph = std::uint64_t(c.padded_height);
  if (id == CaseEntry::kLoopCenter) {
    return (1ull << 63) |
           (((std::uint64_t(s + 1) * ph + loop.cube_y) * pw + loop.cube_x) * 4 + loop.loop);
  }
  const int lo = kEdgeCorners[id][0];
  const std::uint64_t gx = loop.cube_x + kCornerOffset[lo][0];
  const std::uint64_t gy = loop.cube_y + kCornerOffset[lo][1];
  const std::uint64_t k = std::uint64_t(s + 1 + kCornerOffset[lo][2]);
  return ((k * ph + gy) * pw + gx) * 3 + std::uint64_t(kEdgeAxis[id]);
}

// Stage C': the three edges of one triangle, for the local curvature.

// patches: the slab's patches while it is polygonised.
void add_half_edges(const SlabContext& c, int s, const CubeLoop& loop, const std::array<std::uint8_t, 3>& tri,
                    std::uint32_t patch, const std::array<double, 3>& variance,
                    Patches& patches, SlabEdges& edges) {
  const auto& vtx = *loop.vertex;
  const Vec3 normal = unit(
      cross(sub(vtx[tri[1]], vtx[tri[0]]), sub(vtx[tri[2]], vtx[tri[0]])));
  const Sym3 chords = triangle_chords(vtx[tri[0]], vtx[tri[1]], vtx[tri[2]]);
  auto& own = patches[patch].second.curvature[PatchSums::kInsideSlab].chords;
  for (int i = 0; i < 6; ++i) own[i] += chords[i];
  for (int i = 0; i < 3; ++i) {
    const int u = tri[i], w = tri[(i + 1) % 3];
    const std::uint64_t nu = vertex_name(c, s, loop, u), nw = vertex_name(c, s, loop, w);
    HalfEdge h;
    h.forward = nu < nw;
    h.v0 = h.forward ? nu : nw;
    h.v1 = h.forward ? nw : nu;
    h.p0 = vtx[h.forward ? u : w];
    h.p1 = vtx[h.forward ? w : u];
    h.normal = normal;
    h.patch = patch;
    // A segment on the cube's -z / +z face lies in a slice (the table joins
    // two vertices of one face only along the loop).
    if (u < 4 && w < 4) {
      edges.lower_slice.push_back(h);
    } else if (u >= 4 && u < 8 && w >= 4 && w < 8) {
      edges.upper_slice.push_back(h);
    } else {
      edges.inside.add(h, [&](const HalfEdge& a, const HalfEdge& b) {
        add_edge_curvature(patches[a.patch].second, PatchSums::kInsideSlab, a,
                           patches[b.patch].second, PatchSums::kInsideSlab, b, variance);
      });
    }
  }
}

}  // namespace

std::size_t SlabWork::storage_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(joins) + bytes(side_joins) + patch_index.storage_bytes() + bytes(patches) + bytes(sorted) +
         bytes(order) + bytes(rank) + edges.inside.storage_bytes() + bytes(edges.lower_slice) +
         bytes(edges.upper_slice) + bytes(mesh);
}

void measure_slab(const SlabContext& c, const SlabPlace& place, const PreparedSlice& lower,
                  const PreparedSlice& upper, SlabWork& w) {
  const int s = place.s;
  const SliceLabels& ll = lower.labels;
  const SliceLabels& ul = upper.labels;

  // Joins across the slab: pairs of (lower label, upper label) of the same
  // class, sorted and made unique below. A row's runs alternate between the
  // background's join and an object's, so a pair is kept only when it is
  // neither of the last two: few repeats are left to sort.
  auto& joins = w.joins;
  joins.clear();
  auto join = [&](int lower_label, int upper_label) {
    const std::pair p{lower_label, upper_label};
    const std::size_t n = joins.size();
    if ((n < 1 || joins[n - 1] != p) && (n < 2 || joins[n - 2] != p)) joins.push_back(p);
  };
  // Row by row, the overlapping runs of one class (the runs of both rows
  // alternate from out, so a run's class is its parity within the row).
  // Rows that are one run each, the outer background, give row 0's join
  // again: only the rows where either slice has in-pixels are looked at.
  join(0, 0);  // row 0, the ring
  const SliceMask::Span band = lower.mask->rows_in().cover(upper.mask->rows_in());
  for (int y = band.first; y < band.end; ++y) {
    const int a0 = ll.row_begin[y], a1 = ll.row_begin[y + 1];
    const int b0 = ul.row_begin[y], b1 = ul.row_begin[y + 1];
    if (ll.background_row(y) && ul.background_row(y)) continue;
    for (int i = a0, j = b0; i < a1 && j < b1;) {
      if (((i - a0) & 1) == ((j - b0) & 1)) join(ll.runs[i].label, ul.runs[j].label);
      const int ei = ll.run_end(i, y), ej = ul.run_end(j, y);
      if (ei <= ej) ++i;
      if (ej <= ei) ++j;
    }
  }

  SlabInput in;
  in.lower = lower.samples;
  in.upper = upper.samples;
  in.lower_in = lower.mask;
  in.upper_in = upper.mask;
  in.x0_um = -c.pixel_x_um;
  in.y0_um = -c.pixel_y_um;
  in.pixel_x_um = c.pixel_x_um;
  in.pixel_y_um = c.pixel_y_um;
  in.z_lower_um = place.z_lower_um;
  in.z_upper_um = place.z_upper_um;
  in.iso = c.iso;
  in.vertices = c.vertices;
  in.ambiguity = c.ambiguity;
  in.level_derivative = c.level_derivative;

  // The cubes come in raster order: one cursor per corner row (slice, dy).
  std::array<SliceLabels::Cursor, 4> cursors{SliceLabels::Cursor(ll), SliceLabels::Cursor(ll),
                                                 SliceLabels::Cursor(ul), SliceLabels::Cursor(ul)};
  auto label_at = [&](int cx, int cy, int corner) {
    const int* o = kCornerOffset[corner];
    const int label = cursors[std::size_t(2 * o[2] + o[1])].label_at(cx + o[0], cy + o[1]);
    return std::pair{o[2] ? s + 1 : s, label};
  };

  auto& index = w.patch_index;
  auto& patches = w.patches;
  auto& side_joins = w.side_joins;
  index.clear();
  patches.clear();
  side_joins.clear();
  w.mesh.clear();
  w.edges.inside.clear();  // cleared, not replaced: their storage is reused
  w.edges.lower_slice.clear();
  w.edges.upper_slice.clear();
  PatchKey last_key{~0ull, ~0ull};
  std::size_t last_index = 0;
  const std::array<double, 3>& slab_variance = place.blur_variance;

  polygonize_slab(
      in,
      [&](const CubeLoop& loop) {
        const auto [in_slice, in_label] = label_at(loop.cube_x, loop.cube_y,
                                                   loop.entry->loop_in_corner[loop.loop]);
        const auto [out_slice, out_label] = label_at(loop.cube_x, loop.cube_y,
                                                     loop.entry->loop_out_corner[loop.loop]);
        const std::uint32_t tile =
            c.blur_correction ? std::uint32_t(loop.cube_x / kCurvatureTileCubes) |
                                (std::uint32_t(loop.cube_y / kCurvatureTileCubes) << 16)
                          : 0;
        const PatchKey key{LabelForest::key(in_slice, in_label),
                           LabelForest::key(out_slice, out_label), tile};
        if (!(key == last_key)) {
          const auto [slot, inserted] = index.try_emplace(key, std::uint32_t(patches.size()));
          if (inserted) {
            PatchSums sums;
            sums.origin = {in.x0_um + loop.cube_x * in.pixel_x_um,
                           in.y0_um + loop.cube_y * in.pixel_y_um, in.z_lower_um};
            patches.emplace_back(key, sums);
          }
          last_key = key;
          last_index = index.value(slot);
        }
        PatchSums& sums = patches[last_index].second;
        const auto& vtx = *loop.vertex;
        const CaseEntry& entry = *loop.entry;
        const int first_edge = entry.loop_begin[loop.loop];  // a loop's centre lies within its vertices
        sums.add_extent(entry.loop_begin[loop.loop + 1] - first_edge,
                        [&](int i) -> const Vec3& { return vtx[entry.loop_edges[first_edge + i]]; });
        const auto* dvtx = loop.vertex_derivative;  // with per-object levels
        for (int t = entry.loop_triangle_begin[loop.loop]; t < entry.loop_triangle_begin[loop.loop + 1]; ++t) {
          const auto& tri = entry.triangles[t];
          if (c.blur_correction) {  // the normal spread: for the roughness term
            sums.add_triangle<true>(vtx[tri[0]], vtx[tri[1]], vtx[tri[2]]);
          } else {
            sums.add_triangle<false>(vtx[tri[0]], vtx[tri[1]], vtx[tri[2]]);
          }
          if (dvtx) {
            const auto& d = *dvtx;
            sums.add_level_derivative(vtx[tri[0]], vtx[tri[1]], vtx[tri[2]], d[tri[0]], d[tri[1]], d[tri[2]]);
          }
          if (c.keep_mesh) {
            w.mesh.push_back(MeshTriangle{key.object,
                                          {vertex_name(c, s, loop, tri[0]), vertex_name(c, s, loop, tri[1]),
                                           vertex_name(c, s, loop, tri[2])},
                                          {vtx[tri[0]], vtx[tri[1]], vtx[tri[2]]}});
          }
          if (c.blur_correction) {
            add_half_edges(c, s, loop, tri, std::uint32_t(last_index), slab_variance, patches,
                           w.edges);
          }
        }
      },
      [&](int cx, int cy, int face, bool join_in) {
        // The diagonal that the face decision connects: in-corners when
        // joined, out-corners otherwise.
        const int* fc = kFaceCorners[face];
        auto corner_in = [&](int corner) {
          const int* o = kCornerOffset[corner];
          return (o[2] ? upper.mask : lower.mask)->in(cx + o[0], cy + o[1]);
        };
        const bool first_in = corner_in(fc[0]);
        const bool use_first = first_in == join_in;
        const int a = use_first ? fc[0] : fc[1], b = use_first ? fc[2] : fc[3];
        const auto [sa, la] = label_at(cx, cy, a);
        const auto [sb, lb] = label_at(cx, cy, b);
        side_joins.emplace_back(LabelForest::key(sa, la), LabelForest::key(sb, lb));
      });

  std::sort(joins.begin(), joins.end());
  joins.erase(std::unique(joins.begin(), joins.end()), joins.end());

  // Patches in key order; the half-edges waiting in the slices follow them.
  auto& order = w.order;
  auto& rank = w.rank;
  order.resize(patches.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return patches[a].first < patches[b].first; });
  rank.resize(order.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) rank[order[i]] = i;
  w.sorted.clear();
  w.sorted.reserve(patches.size());
  for (std::uint32_t i : order) w.sorted.push_back(std::move(patches[i]));
  for (HalfEdge& h : w.edges.lower_slice) h.patch = rank[h.patch];
  for (HalfEdge& h : w.edges.upper_slice) h.patch = rank[h.patch];
}

}  // namespace pinhole::processing::mc
