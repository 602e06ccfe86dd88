#pragma once

// Welding the triangles of the streaming mesh along their edges, so each edge's
// dihedral angle can be measured (edge_curvature.hpp) without ever holding
// the whole mesh.
//
// Vertices are named globally: a surface vertex by the grid edge it sits on
// (slice, padded y, padded x, axis), a loop-centre vertex by its cube and loop.
// Every mesh edge is used by exactly two triangles. Edges inside a slab are
// paired as soon as the slab is polygonised; edges lying in a slice (on the
// -z / +z faces of its cubes) are shared with the neighbouring slab and wait,
// as half-edges, until both slabs of that slice are done (a slice's worth of
// memory). Pairs are evaluated in a fixed order (sorted by edge name, lower
// slab's triangle first), so the sums do not depend on arrival order.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "measure/edge_curvature.hpp"
#include "runtime/flat_map.hpp"

namespace pinhole::processing::mc {

// One triangle's view of one of its edges.
struct HalfEdge {
  std::uint64_t v0 = 0, v1 = 0;  // vertex names, v0 < v1
  bool forward = false;          // the triangle runs v0 -> v1
  Vec3 p0, p1;                   // positions of v0, v1
  Vec3 normal;                   // unit normal of the triangle (0 if degenerate)
  std::uint32_t patch = 0;       // patch of the triangle within its slab
  bool operator<(const HalfEdge& o) const { return v0 != o.v0 ? v0 < o.v0 : v1 < o.v1; }
  bool same_edge(const HalfEdge& o) const { return v0 == o.v0 && v1 == o.v1; }
};

// Curvature of the edge two half-edges share; symmetric in its arguments.
inline CurvatureSums evaluate_edge(const HalfEdge& h, const HalfEdge& g,
                                   const std::array<double, 3>& blur_variance) {
  const HalfEdge& fwd = h.forward ? h : g;  // the triangle running v0 -> v1
  const HalfEdge& bwd = h.forward ? g : h;
  return edge_curvature(fwd.p0, fwd.p1, fwd.normal, bwd.normal, blur_variance);
}

// Pairs the half-edges of one slab as they come (edges inside the slab).
class SlabEdgePairs {
 public:
  // on_pair(first, second) is called when the second half arrives.
  template <class OnPair>
  void add(const HalfEdge& h, OnPair&& on_pair) {
    const auto [slot, inserted] = open_.try_emplace(Key{h.v0, h.v1}, h);
    if (inserted) return;
    on_pair(open_.value(slot), h);
    open_.erase(slot);
  }
  std::size_t unpaired() const { return open_.size(); }
  void clear() { open_.clear(); }
  std::size_t storage_bytes() const { return open_.storage_bytes(); }

 private:
  struct Key {
    std::uint64_t v0, v1;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return std::size_t(runtime::mix_bits(k.v0 * 0x9E3779B97F4A7C15ull ^ k.v1));
    }
  };
  runtime::FlatMap<Key, HalfEdge, KeyHash> open_;
};

// Pairs the half-edges lying in one slice: `below` from the slab under it,
// `above` from the slab over it. Calls on_pair(below_half, above_half) in
// edge-name order; returns the number of half-edges left unpaired (0 on a
// closed surface).
template <class OnPair>
std::size_t pair_slice_edges(std::vector<HalfEdge>& below, std::vector<HalfEdge>& above,
                             OnPair&& on_pair) {
  std::sort(below.begin(), below.end());
  std::sort(above.begin(), above.end());
  std::size_t i = 0, j = 0, unpaired = 0;
  while (i < below.size() && j < above.size()) {
    if (below[i].same_edge(above[j])) {
      on_pair(below[i++], above[j++]);
    } else if (below[i] < above[j]) {
      ++i, ++unpaired;
    } else {
      ++j, ++unpaired;
    }
  }
  return unpaired + (below.size() - i) + (above.size() - j);
}

}  // namespace pinhole::processing::mc
