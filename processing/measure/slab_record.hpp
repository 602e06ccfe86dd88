#pragma once

// What the measurer keeps of one slab (two z-adjacent slices) once it is
// measured: its surface's integrals, patch by patch, and, when asked, its
// triangles.

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "measure/surface_integrals.hpp"
#include "runtime/flat_map.hpp"

namespace pinhole::processing::mc {

// A patch: the triangles of one slab on one object/background interface,
// within one tile of the slab (tiles only when the blur correction is on: the
// area correction multiplies curvature and shift tile by tile, see
// blur_correction.hpp).
struct PatchKey {
  std::uint64_t object, background;
  std::uint32_t tile = 0;
  bool operator<(const PatchKey& o) const {
    if (object != o.object) return object < o.object;
    return background != o.background ? background < o.background : tile < o.tile;
  }
  bool operator==(const PatchKey& o) const = default;
};
struct PatchKeyHash {
  std::size_t operator()(const PatchKey& k) const {
    return std::size_t(runtime::mix_bits((k.object * 0x9E3779B97F4A7C15ull ^ k.background) * 31 + k.tile));
  }
};
using Patches = std::vector<std::pair<PatchKey, PatchSums>>;

// Tile size in cubes (x and y) for the area correction: large enough that
// the mesh's voxel-scale wiggles average out of the curvature, small next to
// an object's radius of curvature.
constexpr int kCurvatureTileCubes = 4;

// One triangle kept for mesh(): its vertices by global name (mesh_edges.hpp)
// and position, and the slice component of its object.
struct MeshTriangle {
  std::uint64_t object_label = 0;
  std::array<std::uint64_t, 3> name{};
  std::array<Vec3, 3> position{};
};

struct SlabRecord {
  bool started = false;    // both slices present: to be measured
  bool submitted = false;  // parallel mode: its task is on the pool
  bool measured = false;
  Patches patches;  // sorted by key
  // With the blur correction: once every edge of the slab is paired, its
  // curvature tiles are folded into one patch per object/background pair and
  // each patch's correction (volume, area) is kept here, by patch. Memory per
  // slab is then a few patches, not one per tile.
  bool folded = false;
  std::vector<std::array<double, 2>> corrections;
  std::vector<MeshTriangle> mesh;  // in polygonisation order (keep_mesh only)
};

}  // namespace pinhole::processing::mc
