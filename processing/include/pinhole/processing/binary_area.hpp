#pragma once

// Volume and surface area of the objects of a binary (segmented) stack, such
// as a segmentation's 0/1 or 0/255 output, without a surface mesh.
//
// Area by Crofton's formula: the area of a surface is twice the mean, over
// all line directions, of the number of times lines of that direction cross
// it, per unit line density. The measurer counts in-out crossings along the
// lattice lines of 33 direction families (the voxel steps (a, b, c) with
// |a|, |b| <= 2 and c in {0, 1}: two slices at a time); an area rule turns
// the counts into um^2 with one weight per family, derived from the voxel
// size. See docs/measurement.md, "Binary masks", for the rules and their
// accuracy.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/slice.hpp"

namespace pinhole::processing {

// A voxel step: from voxel (x, y, z) to (x + dx, y + dy, z + dz).
struct LatticeStep {
  int dx = 0, dy = 0, dz = 0;
};

inline constexpr int kLineFamilies = 33;
// The families in the order of BinaryObject::crossings: the 13 steps of the
// 3x3x3 neighbourhood first (x, y, z axes at 0, 1, 2), then the 20 longer ones.
const std::array<LatticeStep, kLineFamilies>& line_families();
inline constexpr int kNeighbourhoodFamilies = 13;

using VoxelSize = std::array<double, 3>;  // x, y, z in um
using FamilyWeights = std::array<double, kLineFamilies>;

// Which line families a Crofton rule uses.
enum class CroftonDirections {
  Lattice13,  // the 3x3x3 neighbourhood's (the classic rule)
  Lattice33,  // all 33
};

// How the families' directions share the sphere (each weight is the share of
// directions its family stands for; they sum to 1).
enum class CroftonWeights {
  // Minimise the mean-square area error over planes of uniformly random
  // orientation, with the weights summing to 1 (which makes the rule
  // unbiased over random orientations); computed exactly from the directions'
  // angles, no weight negative.
  MeanSquare,
  // The area of each direction's spherical Voronoi cell (the classic choice).
  Voronoi,
};

// Weights of the families a rule uses (0 for the others), summing to 1, for
// the directions these steps take on a lattice of this voxel size.
FamilyWeights crofton_weights(const VoxelSize& voxel_um, CroftonDirections directions,
                              CroftonWeights weights);
// Root-mean-square relative area error of a Crofton rule with these weights
// over planes of uniformly random orientation (exact, from the directions'
// angles): what the direction sampling alone costs.
double crofton_rms_plane_error(const VoxelSize& voxel_um, const FamilyWeights& weights);
// The relative area error of the rule for a plane of unit normal n (x, y, z,
// physical): 2 sum_i w_i |n . u_i| - 1.
double crofton_plane_error(const VoxelSize& voxel_um, const FamilyWeights& weights,
                           const std::array<double, 3>& normal);

// The extremes of crofton_plane_error over all plane orientations. The error
// is 2 h(n) - 1 with h the support function of the zonotope sum_i w_i [-u_i,
// u_i]: its lowest value is at a vertex of the great circles n . u_i = 0 (all
// are tried: exact), its highest the zonotope's largest vertex (the cells met
// around every such vertex).
struct PlaneErrorRange {
  double lowest = 0, highest = 0;
  std::array<double, 3> lowest_normal{};
};
PlaneErrorRange crofton_plane_error_range(const VoxelSize& voxel_um, const FamilyWeights& weights);

// um^2 per crossing of each family: area = sum over families of this times
// the object's crossings.
using AreaRule = std::array<double, kLineFamilies>;
// Crofton: 2 w_i V / |v_i| (V the voxel volume, |v_i| the step's length: the
// lattice lines of family i are |v_i| / V per um^2).
AreaRule crofton_area_rule(const VoxelSize& voxel_um, CroftonDirections directions,
                           CroftonWeights weights);
// The exposed voxel faces: an axis crossing is one face.
AreaRule exposed_faces_area_rule(const VoxelSize& voxel_um);

enum class BinaryAreaMethod {
  Crofton,       // 33 families, mean-square weights (the recommended rule)
  ExposedFaces,  // the voxel faces between in and out (overestimates, up to 50 %)
};
std::string_view to_string(BinaryAreaMethod method);
std::optional<BinaryAreaMethod> parse_binary_area_method(std::string_view text);  // "crofton",
                                                                                  // "faces"
AreaRule area_rule(const VoxelSize& voxel_um, BinaryAreaMethod method);

struct BinaryMeasureSettings {
  // A voxel is in when its value >= level: 1 = nonzero.
  double level = 1;
  BinaryAreaMethod method = BinaryAreaMethod::Crofton;
  double min_object_um3 = 0;  // smaller objects are counted, not listed
};

// One object: a connected component of in-voxels, 26-connected (voxels
// sharing a face, an edge or a corner are joined).
struct BinaryObject {
  int id = 0;  // 1-based, in raster order (z, y, x) of the object's first voxel
  std::uint64_t voxels = 0;
  double volume_um3 = 0;  // voxels x voxel volume
  // By the settings' method; counts every boundary of the object, the walls of
  // cavities included.
  double area_um2 = 0;
  std::array<double, 3> centroid_um{};  // of its voxels' centres, x, y, z
  // The extent of its voxels (centres +- half a voxel); voxel (i, j, k) is
  // centred at (i dx, j dy, k dz).
  std::array<double, 3> bbox_min_um{}, bbox_max_um{};
  bool touches_border = false;  // has a voxel on the stack's outer faces
  // In-out crossings per line family (line_families() order): apply any
  // AreaRule to them. A line leaving the stack crosses the boundary there.
  std::array<std::int64_t, kLineFamilies> crossings{};
};

struct BinaryMeasurement {
  std::vector<BinaryObject> objects;  // only objects with volume >= min_object_um3
  int small_objects = 0;
  double level = 1;
  BinaryAreaMethod method = BinaryAreaMethod::Crofton;
  AreaRule rule{};  // the rule area_um2 was computed with
};

// Measures every object of a binary stack while its slices arrive in z
// order; keeps two slices (as bits) and the objects they cut.
class BinaryMeasurer {
 public:
  // Throws std::invalid_argument on an unusable grid (empty, depth < 1),
  // voxel size (not positive and finite) or level (not finite).
  BinaryMeasurer(Grid grid, double step_z_um, BinaryMeasureSettings settings);
  ~BinaryMeasurer();
  BinaryMeasurer(BinaryMeasurer&&) noexcept;
  BinaryMeasurer& operator=(BinaryMeasurer&&) noexcept;

  // grid_index must be the number of slices pushed so far. Throws
  // std::invalid_argument on a wrong size, bits other than 8 or 16, or an
  // index out of order.
  void push(int grid_index, const SliceView& slice);
  bool complete() const;
  BinaryMeasurement result() const;  // throws std::logic_error unless complete()

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pinhole::processing
