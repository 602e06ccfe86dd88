// Generation of the marching-cubes case table from the face rule.
//
// Stage 1 - crossings. A corner is "in" when its value is >= iso. Every edge
// whose two corners differ carries one surface vertex.
//
// Stage 2 - the face rule. The surface meets each cube face in segments that
// join the face's crossings in pairs. A face with two crossings has one
// segment. A face with four (two diagonal in-corners, two diagonal out-corners)
// is ambiguous: either the in-corners are joined across the face (the segments
// cut off the two out-corners) or they are separated (the segments cut off the
// two in-corners). The decision is taken per face by the caller (asymptotic
// decider, or a fixed larger/smaller-volume choice), so both cubes sharing a
// face draw the same segments and the surface has no cracks.
//
// Stage 3 - orientation. Each segment is directed so that, seen from outside the
// cube, the in-side lies to its right: t = d x n_f, with d pointing across the
// segment from the in-ends to the out-ends of its two edges and n_f the outward
// face normal. Then the loops chained from the segments have their right-hand
// normal pointing from in to out, in every cube, so neighbouring triangles use
// their shared edges in opposite directions.
//
// Stage 4 - loops. Every crossing lies on exactly two faces, so it has exactly
// one incoming and one outgoing segment: the segments chain into closed loops.
//
// Stage 5 - triangulation. Each loop is triangulated without a diagonal between
// two vertices on a common cube face: the neighbour across that face might
// draw the same diagonal, and the welded mesh would have an edge shared by four
// triangles. Preferred is a fan whose apex is the vertex just before the loop's
// highest-numbered edge (this reproduces the report's worked example, case 45,
// triangle for triangle); then fans from the other vertices; then any
// triangulation, found by a small search; and for the few loops that have
// none, a fan around an extra vertex at the loop's centroid (owned by the
// cube alone, so it cannot collide with a neighbour).
//
// No table is pasted: the 256 x 2^(ambiguous faces) entries are all built by
// these rules, when the library is built (case_table_generator.cpp).

#include "measure/case_table.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "measure/cube_geometry.hpp"

namespace pinhole::processing::mc {
namespace {

bool corner_in(int cube_case, int corner) { return ((cube_case >> corner) & 1) != 0; }

struct V3 {
  double x, y, z;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

V3 corner_pos(int c) {
  return {double(kCornerOffset[c][0]), double(kCornerOffset[c][1]), double(kCornerOffset[c][2])};
}
V3 edge_mid(int e) { return 0.5 * (corner_pos(kEdgeCorners[e][0]) + corner_pos(kEdgeCorners[e][1])); }

int in_end(int cube_case, int e) {
  return corner_in(cube_case, kEdgeCorners[e][0]) ? kEdgeCorners[e][0] : kEdgeCorners[e][1];
}
int out_end(int cube_case, int e) {
  return corner_in(cube_case, kEdgeCorners[e][0]) ? kEdgeCorners[e][1] : kEdgeCorners[e][0];
}

bool crossed(int cube_case, int e) {
  return corner_in(cube_case, kEdgeCorners[e][0]) != corner_in(cube_case, kEdgeCorners[e][1]);
}

[[noreturn]] void fail(int cube_case, int join_mask, const std::string& what) {
  throw std::logic_error("case table generation, case " + std::to_string(cube_case) +
                         " join mask " + std::to_string(join_mask) + ": " + what);
}

// Bit b of kSharedFace[a]: edges a and b lie on a common cube face. The
// triangulation asks this for every candidate diagonal of every loop of all
// 256 x 2^(ambiguous faces) entries, so it is a look-up.
constexpr std::array<std::uint16_t, 12> shared_face_masks() {
  std::array<std::uint16_t, 12> masks{};
  for (int f = 0; f < 6; ++f) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) masks[kFaceEdges[f][i]] |= std::uint16_t(1u << kFaceEdges[f][j]);
    }
  }
  return masks;
}
constexpr std::array<std::uint16_t, 12> kSharedFace = shared_face_masks();
bool share_face(int a, int b) { return (kSharedFace[a] >> b) & 1; }

// A loop's vertices (edge ids) in loop order, without the heap: the search
// below recurses on sub-polygons of at most 12.
struct Polygon {
  std::array<int, 12> v{};
  int size = 0;
  void push(int e) { v[size++] = e; }
};
using Triangles = std::vector<std::array<int, 3>>;

// Triangulates poly so that no diagonal joins two vertices on a common face;
// appends to out. False if none.
bool triangulate_polygon(const Polygon& poly, Triangles& out) {
  const int n = poly.size;
  if (n == 3) {
    out.push_back({poly.v[0], poly.v[1], poly.v[2]});
    return true;
  }
  // The triangle on side (v[0], v[1]) has its third vertex at some k >= 2.
  for (int k = 2; k < n; ++k) {
    if (k != 2 && share_face(poly.v[1], poly.v[k])) continue;
    if (k != n - 1 && share_face(poly.v[0], poly.v[k])) continue;
    const std::size_t mark = out.size();
    out.push_back({poly.v[0], poly.v[1], poly.v[k]});
    Polygon right, left;
    for (int i = 1; i <= k; ++i) right.push(poly.v[i]);
    for (int i = k; i < n; ++i) left.push(poly.v[i]);
    left.push(poly.v[0]);
    if ((right.size < 3 || triangulate_polygon(right, out)) && (left.size < 3 || triangulate_polygon(left, out))) {
      return true;
    }
    out.resize(mark);
  }
  return false;
}

// Rotates loop[0..size) so that the apex comes first and returns its triangles.
Triangles triangulate(std::array<int, 12>& loop, int size) {
  int highest = 0;
  for (int i = 1; i < size; ++i) {
    if (loop[i] > loop[highest]) highest = i;
  }
  const int preferred = (highest + size - 1) % size;
  auto rotated = [&](int first) {
    Polygon poly;
    for (int i = 0; i < size; ++i) poly.push(loop[(first + i) % size]);
    return poly;
  };
  for (int shift = 0; shift < size; ++shift) {
    const Polygon poly = rotated((preferred + shift) % size);
    bool fan_ok = true;
    for (int i = 2; i + 1 < size; ++i) fan_ok = fan_ok && !share_face(poly.v[0], poly.v[i]);
    if (!fan_ok) continue;
    std::copy(poly.v.begin(), poly.v.begin() + size, loop.begin());
    Triangles tris;
    for (int i = 1; i + 1 < size; ++i) tris.push_back({poly.v[0], poly.v[i], poly.v[i + 1]});
    return tris;
  }
  Triangles tris;
  for (int shift = 0; shift < size; ++shift) {
    const Polygon poly = rotated((preferred + shift) % size);
    tris.clear();
    if (triangulate_polygon(poly, tris)) {
      std::copy(poly.v.begin(), poly.v.begin() + size, loop.begin());
      return tris;
    }
  }
  // Centroid fan: vertex id kLoopCenter stands for the mean of the loop's vertices.
  tris.clear();
  for (int i = 0; i < size; ++i) tris.push_back({CaseEntry::kLoopCenter, loop[i], loop[(i + 1) % size]});
  return tris;
}

}  // namespace

std::uint8_t ambiguous_faces(int cube_case) {
  std::uint8_t mask = 0;
  for (int f = 0; f < 6; ++f) {
    const int* c = kFaceCorners[f];
    const bool a = corner_in(cube_case, c[0]), b = corner_in(cube_case, c[1]);
    const bool cc = corner_in(cube_case, c[2]), d = corner_in(cube_case, c[3]);
    if (a == cc && b == d && a != b) mask |= std::uint8_t(1u << f);
  }
  return mask;
}

CaseEntry build_case(int cube_case, int join_mask) {
  const std::uint8_t ambiguous = ambiguous_faces(cube_case);
  join_mask &= ambiguous;
  // Stage 2 + 3: directed segments, next[e] = the edge the loop goes to from e.
  std::array<int, 12> next, prev;
  next.fill(-1);
  prev.fill(-1);
  auto add_segment = [&](int f, int ea, int eb) {
    const V3 in_mid = 0.5 * (corner_pos(in_end(cube_case, ea)) + corner_pos(in_end(cube_case, eb)));
    const V3 out_mid =
        0.5 * (corner_pos(out_end(cube_case, ea)) + corner_pos(out_end(cube_case, eb)));
    const V3 d = out_mid - in_mid;
    const V3 n{double(kFaceNormal[f][0]), double(kFaceNormal[f][1]), double(kFaceNormal[f][2])};
    if (dot(edge_mid(eb) - edge_mid(ea), cross(d, n)) < 0) std::swap(ea, eb);
    if (next[ea] != -1 || prev[eb] != -1) fail(cube_case, join_mask, "vertex with two segments");
    next[ea] = eb;
    prev[eb] = ea;
  };
  for (int f = 0; f < 6; ++f) {
    const int* fc = kFaceCorners[f];
    const int* fe = kFaceEdges[f];
    if ((ambiguous >> f) & 1) {
      // Ambiguous: cut off the corners of the class that is not joined. Corner i
      // of the face lies between face edges i-1 and i.
      const bool join_in = ((join_mask >> f) & 1) != 0;
      for (int i = 0; i < 4; ++i) {
        if (corner_in(cube_case, fc[i]) != join_in) add_segment(f, fe[(i + 3) % 4], fe[i]);
      }
      continue;
    }
    int crossing[2], count = 0;
    for (int i = 0; i < 4; ++i) {
      if (crossed(cube_case, fe[i])) crossing[count++] = fe[i];
    }
    if (count == 2) add_segment(f, crossing[0], crossing[1]);
    if (count != 0 && count != 2) fail(cube_case, join_mask, "face with odd crossings");
  }

  CaseEntry entry;
  for (int e = 0; e < 12; ++e) {
    if (!crossed(cube_case, e)) continue;
    entry.edge_mask |= std::uint16_t(1u << e);
    if (next[e] == -1 || prev[e] == -1) fail(cube_case, join_mask, "open loop");
  }

  // Stage 4: chain into loops, in order of their lowest edge (deterministic).
  std::array<bool, 12> used{};
  int edge_count = 0;
  for (int start = 0; start < 12; ++start) {
    if (!crossed(cube_case, start) || used[start]) continue;
    const int l = entry.loop_count;
    if (l == CaseEntry::kMaxLoops) fail(cube_case, join_mask, "too many loops");
    entry.loop_begin[l] = std::uint8_t(edge_count);
    std::array<int, 12> loop;
    int size = 0;
    for (int e = start; !used[e]; e = next[e]) {
      used[e] = true;
      loop[size++] = e;
    }
    if (size < 3) fail(cube_case, join_mask, "degenerate loop");
    // Stage 5: triangulate (the loop is rotated so that the chosen apex comes first).
    const Triangles tris = triangulate(loop, size);
    for (int i = 0; i < size; ++i) entry.loop_edges[edge_count++] = std::uint8_t(loop[i]);
    entry.loop_in_corner[l] = std::uint8_t(in_end(cube_case, loop[0]));
    entry.loop_out_corner[l] = std::uint8_t(out_end(cube_case, loop[0]));
    entry.loop_triangle_begin[l] = entry.triangle_count;
    if (tris.size() == std::size_t(size)) entry.loop_has_center |= std::uint8_t(1u << l);
    if (entry.triangle_count + tris.size() > CaseEntry::kMaxTriangles) {
      fail(cube_case, join_mask, "too many triangles");
    }
    for (const auto& t : tris) {
      entry.triangles[entry.triangle_count++] = {std::uint8_t(t[0]), std::uint8_t(t[1]),
                                                 std::uint8_t(t[2])};
    }
    ++entry.loop_count;
  }
  entry.loop_begin[entry.loop_count] = std::uint8_t(edge_count);
  entry.loop_triangle_begin[entry.loop_count] = entry.triangle_count;
  return entry;
}

}  // namespace pinhole::processing::mc
