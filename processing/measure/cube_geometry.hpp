#pragma once

// Cube numbering used throughout the measurer. It is the 1998 report's (Fig. 6):
// voxel i+1 of the report is corner i here and sets bit i of the case index;
// edges are numbered as in its Fig. 6(b), which its worked example pins down
// (case 45 -> edges {11,10,8, 8,10,0, 10,1,0, 5,4,9}).
//
//   corners (x, y, layer): 0 (0,0,0)  1 (1,0,0)  2 (1,1,0)  3 (0,1,0)
//                          4 (0,0,1)  5 (1,0,1)  6 (1,1,1)  7 (0,1,1)
//   edges: 0..3 around the lower face (0-1, 1-2, 2-3, 3-0), 4..7 the same around
//          the upper face, 8..11 the vertical edges 0-4, 1-5, 2-6, 3-7.
// Layer 0 is the lower slice of the slab, layer 1 the upper one.

namespace pinhole::processing::mc {

// Corner i sits at (x, y, layer) offsets within the cube; layer 0 is the lower slice.
inline constexpr int kCornerOffset[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                            {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

// Edge e joins corners {lo, hi}, lo being the end with the smaller coordinate, so
// an edge's vertex is computed identically by every cube that shares it.
inline constexpr int kEdgeCorners[12][2] = {{0, 1}, {1, 2}, {3, 2}, {0, 3}, {4, 5}, {5, 6},
                                            {7, 6}, {4, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

// Faces: -x, +x, -y, +y, -z (lower slice), +z (upper slice). Corners in cyclic
// order; kFaceEdges[f][i] joins kFaceCorners[f][i] and kFaceCorners[f][(i+1)%4].
enum Face { kFaceMinusX, kFacePlusX, kFaceMinusY, kFacePlusY, kFaceMinusZ, kFacePlusZ };
inline constexpr int kFaceCorners[6][4] = {{0, 3, 7, 4}, {1, 2, 6, 5}, {0, 1, 5, 4},
                                           {3, 2, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}};
inline constexpr int kFaceEdges[6][4] = {{3, 11, 7, 8}, {1, 10, 5, 9}, {0, 9, 4, 8},
                                         {2, 10, 6, 11}, {0, 1, 2, 3}, {4, 5, 6, 7}};
inline constexpr int kFaceNormal[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0},
                                          {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};

// Axis along which edge e runs (0 = x, 1 = y, 2 = z).
constexpr int edge_axis(int e) {
  for (int a = 0; a < 3; ++a) {
    if (kCornerOffset[kEdgeCorners[e][0]][a] != kCornerOffset[kEdgeCorners[e][1]][a]) return a;
  }
  return -1;
}
// edge_axis() of each edge, a table for the per-vertex loops.
inline constexpr int kEdgeAxis[12] = {edge_axis(0), edge_axis(1), edge_axis(2),  edge_axis(3),
                                      edge_axis(4), edge_axis(5), edge_axis(6),  edge_axis(7),
                                      edge_axis(8), edge_axis(9), edge_axis(10), edge_axis(11)};

}  // namespace pinhole::processing::mc
