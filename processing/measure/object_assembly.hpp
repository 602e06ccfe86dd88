#pragma once

// Stage D, assembly, at snapshot()/result(): labels are resolved to their
// sets (LabelForest, smallest key wins), and the patches are summed per
// object and per background component in slab order, so the bits do not
// depend on arrival order. An object's material volume is the sum over all
// its shells; its outer shell is the interface with the background component
// that gives the largest enclosed volume (the outside, as opposed to its
// cavities, whose interfaces enclose negative volume); the outer shell gives
// the enclosed volume, the area, the centroid and the sphericity. With the
// blur correction on, each shell's correction is held to what the blur
// allows (correction_limits.hpp), and objects it does not resolve are
// listed uncorrected.

#include <cstdint>
#include <map>
#include <vector>

#include "measure/label_forest.hpp"
#include "measure/slab_record.hpp"
#include "measure/slice_record.hpp"
#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/surface_mesh.hpp"

namespace pinhole::processing::mc {

class BlurCorrection;
class ObjectLevels;

// What the forest knows of each 2-D component, by forest node.
struct ComponentInfo {
  bool is_in = false;
  bool edge = false;  // in: touches the padding; out: contains padding
  std::uint64_t voxels = 0;
};

struct AssemblyInput {
  const LabelForest& forest;
  const std::vector<ComponentInfo>& components;  // by forest node
  const std::vector<SlabRecord>& slabs;          // slab s at s + 1
  const SliceTable& slices;                      // their step labels (per-object levels)
  double iso = 0;
  double min_object_um3 = 0;
  const BlurCorrection* blur = nullptr;    // null: no blur correction
  const ObjectLevels* levels = nullptr;    // null: the channel's level for every object
};

// The objects of the slabs measured so far, into res.objects (and
// res.small_objects); ids, when given, receives each listed object's id by
// its root key.
void assemble_objects(const AssemblyInput& in, MeasurementResult& res,
                      std::map<std::uint64_t, int>* ids = nullptr);

// The kept triangles, slab by slab in z order, vertices numbered by first
// use (the arrival order never shows in the file), tagged with ids.
SurfaceMesh assemble_mesh(const std::vector<SlabRecord>& slabs, const LabelForest& forest,
                          const std::map<std::uint64_t, int>& ids);

}  // namespace pinhole::processing::mc
