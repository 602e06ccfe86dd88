#pragma once

#include <cstdint>
#include <vector>

#include "dividing/cube_faces.hpp"
#include "dividing/cube_octree.hpp"
#include "dividing/cube_pieces.hpp"
#include "dividing/sums_forest.hpp"

namespace pinhole::processing::dividing {

struct SweepGrid {
  int width = 0, height = 0, depth = 0;  // samples
  double pixel_x_um = 0, pixel_y_um = 0;
  double iso = 0;
  int levels = 0;
};

// Measures a stack slab by slab (the cubes between two z-adjacent slices), in
// z order: divides each straddling cube, joins inside cells into objects
// through shared faces, and adds every piece's volume, exposed faces
// (the stack's border included), moments, bounds and samples to its object.
// Between slabs it keeps the last slab's top sides only.
class SlabSweep {
 public:
  explicit SlabSweep(const SweepGrid& grid);

  // Slab k: slices k and k + 1 (width * height samples each) at z_lower and
  // z_upper (um, axial scale applied). Objects are created in, and joined in,
  // `objects`.
  void measure(int k, const std::uint16_t* lower, const std::uint16_t* upper, double z_lower,
               double z_upper, SumsForest& objects);
  // Objects with inside cells on the top face of the last slab measured.
  const std::vector<int>& top_objects() const { return top_objects_; }

 private:
  void measure_cube(int k, int j, int i, const CubeCorners& c);
  void divide(int i, int j, const CubeCorners& c);
  void add_uniform(int i, int j);
  void x_side(const CubeSide& cur);
  void y_side(int i, const CubeSide& cur);
  void z_side(int i, const CubeSide& cur);
  void borders(int k, int j, int i, const CubeSide& cur);
  void count_voxels(int k, int j, int i, const CubeCorners& c, const CubeSide& cur);
  void record_sides(int i, const CubeSide& cur);
  void expand_below(int k, int j);
  void clear_below(int k, int j);
  void mark_active(int k, int j, const std::uint16_t* l0, const std::uint16_t* l1,
                   const std::uint16_t* u0, const std::uint16_t* u1);
  static void reset_sides(std::vector<CubeSide>& sides, std::vector<int>& touched);
  void resolve();

  int new_node();
  void join_nodes(int a, int b);
  void link(int node, int object);
  int merge_objects(int a, int b);
  void expose(int node, std::int64_t cells, double area, bool border = false);

  SweepGrid g_;
  int n_, cols_, rows_, slabs_;
  int first_in_;  // the smallest sample >= iso
  double z0_ = 0, dz_ = 0, cell_volume_ = 0;
  double face_area_[3] = {};  // of one cell's face normal to x, y, z

  SumsForest nodes_;              // this slab's pieces
  std::vector<int> node_object_;  // per node root: its object, or -1
  SumsForest* objects_ = nullptr;
  std::uint64_t next_key_ = 0;  // scan order of the pieces, over the whole stack

  // The cube in hand and the one before it in its row.
  std::vector<LineRun> runs_, left_runs_;
  std::vector<int> line_node_, left_line_node_;
  CubeKind left_kind_ = CubeKind::Outside;
  int node_ = -1, left_node_ = -1;  // an inside cube's node
  CubePieces pieces_;
  std::vector<LineRun> side_runs_;  // a straddling cube's y = 0 side, gathered
  std::vector<int> side_owners_;

  // Sides towards the next row: the previous row's (back) and this row's,
  // Outside but where touched says.
  std::vector<CubeSide> back_, row_;
  std::vector<int> back_touched_, row_touched_;
  FacePool back_pool_, row_pool_;
  // The previous slab's top sides of the row in hand (Outside elsewhere).
  std::vector<CubeSide> below_;
  std::vector<std::uint8_t> column_in_;  // per column of the row in hand: a sample >= iso
  std::vector<std::uint8_t> active_;     // per cube of the row in hand: something to measure
  // Top sides, row by row: the previous slab's and this slab's.
  std::vector<SideSpan> prev_spans_, cur_spans_;
  std::vector<int> prev_row_begin_, cur_row_begin_;
  FacePool prev_top_, cur_top_;
  std::vector<int> top_objects_;
};

}  // namespace pinhole::processing::dividing
