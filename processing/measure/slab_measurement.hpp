#pragma once

// Stage C, slab measurement: as soon as both slices of a slab are prepared,
// the slab is polygonised (slab_polygonizer.hpp); the components of its two
// slices are joined where the surface joins them (in-in z-edges, out-out
// z-edges, and the diagonals of ambiguous side faces); every loop's triangles
// are summed (surface_integrals.hpp) into a patch keyed by the component of
// one of the loop's in-corners and the background component of one of its
// out-corners. With the blur correction each triangle's edges are kept for
// the local curvature (blur_correction.hpp).

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "measure/mesh_edges.hpp"
#include "measure/slab_polygonizer.hpp"
#include "measure/slab_record.hpp"
#include "measure/slice_preparation.hpp"
#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "runtime/flat_map.hpp"

namespace pinhole::processing::mc {

// The half-edges of one slab: paired at once inside it, or left waiting in
// its lower / upper slice.
struct SlabEdges {
  SlabEdgePairs inside;
  std::vector<HalfEdge> lower_slice, upper_slice;
};

// What measuring one slab yields, before it touches the shared state. Kept
// between slabs so that steady-state streaming does not allocate it anew.
struct SlabWork {
  std::vector<std::pair<int, int>> joins;  // (lower label, upper label), sorted, unique
  std::vector<std::pair<std::uint64_t, std::uint64_t>> side_joins;  // label keys
  runtime::FlatMap<PatchKey, std::uint32_t, PatchKeyHash> patch_index;
  Patches patches;  // in order of first use
  Patches sorted;   // the same in key order
  std::vector<std::uint32_t> order, rank;
  SlabEdges edges;  // patch indices refer to `sorted`
  std::vector<MeshTriangle> mesh;
  int home = 0;  // parallel mode: the thread slot that took it (BufferReserve)

  std::size_t storage_bytes() const;
};

// What every slab is measured with, fixed once the iso-level is known.
struct SlabContext {
  double pixel_x_um = 0, pixel_y_um = 0;
  int padded_width = 0, padded_height = 0;
  double iso = 0;
  VertexMode vertices = VertexMode::Exact;
  AmbiguityMode ambiguity = AmbiguityMode::Asymptotic;
  bool keep_mesh = false;
  bool level_derivative = false;  // per-object levels: dV/diso, dA/diso too
  bool blur_correction = false;   // curvature tiles and half-edges

  static SlabContext of(const Grid& grid, const MeasureSettings& settings, double iso, bool level_derivative,
                        bool blur_correction) {
    return SlabContext{grid.pixel_x_um,     grid.pixel_y_um,    grid.width + 2,   grid.height + 2,
                       iso,                 settings.vertices,  settings.ambiguity, settings.keep_mesh,
                       level_derivative,    blur_correction};
  }
};

// The slab between slices s and s + 1 (s = -1 .. depth - 1).
struct SlabPlace {
  int s = 0;
  double z_lower_um = 0, z_upper_um = 0;
  std::array<double, 3> blur_variance{};  // at the slab (blur correction only)
};

// Reads the two prepared slices and the context, writes only w, so any
// thread may run it.
void measure_slab(const SlabContext& context, const SlabPlace& place, const PreparedSlice& lower,
                  const PreparedSlice& upper, SlabWork& w);

}  // namespace pinhole::processing::mc
