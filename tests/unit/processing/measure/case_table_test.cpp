// The generated case table: the rules' own entries, the structure of every
// entry, crack-freedom and orientation across every face, closure of every
// case in every mode, and the 1998 report's worked example.

#include "measure/case_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <iostream>
#include <random>
#include <set>
#include <vector>

#include "measure/cube_geometry.hpp"
#include "support/volume_mesh.hpp"

namespace pinhole::processing {
namespace {

using mc::CaseEntry;
using mc::CaseTable;

constexpr AmbiguityMode kModes[] = {AmbiguityMode::Asymptotic, AmbiguityMode::LargerVolume,
                                    AmbiguityMode::SmallerVolume};

bool corner_in(int c, int corner) { return (c >> corner) & 1; }

// Faces on which an edge lies.
std::vector<int> faces_of_edge(int e) {
  std::vector<int> f;
  for (int face = 0; face < 6; ++face) {
    for (int i = 0; i < 4; ++i) {
      if (mc::kFaceEdges[face][i] == e) f.push_back(face);
    }
  }
  return f;
}

int common_face(int a, int b) {
  for (int fa : faces_of_edge(a)) {
    for (int fb : faces_of_edge(b)) {
      if (fa == fb) return fa;
    }
  }
  return -1;
}

// Directed segments (edge -> next edge) that an entry draws on a face.
std::set<std::pair<int, int>> segments_on_face(const CaseEntry& entry, int face) {
  std::set<std::pair<int, int>> seg;
  for (int l = 0; l < entry.loop_count; ++l) {
    const int b = entry.loop_begin[l], n = entry.loop_begin[l + 1] - b;
    for (int i = 0; i < n; ++i) {
      const int e0 = entry.loop_edges[b + i], e1 = entry.loop_edges[b + (i + 1) % n];
      if (common_face(e0, e1) == face) seg.insert({e0, e1});
    }
  }
  return seg;
}

// Mirror of the cube along `axis`: corner and edge permutations.
int mirror_corner(int c, int axis) {
  int o[3] = {mc::kCornerOffset[c][0], mc::kCornerOffset[c][1], mc::kCornerOffset[c][2]};
  o[axis] = 1 - o[axis];
  for (int k = 0; k < 8; ++k) {
    if (mc::kCornerOffset[k][0] == o[0] && mc::kCornerOffset[k][1] == o[1] &&
        mc::kCornerOffset[k][2] == o[2]) {
      return k;
    }
  }
  return -1;
}
int mirror_edge(int e, int axis) {
  const int a = mirror_corner(mc::kEdgeCorners[e][0], axis);
  const int b = mirror_corner(mc::kEdgeCorners[e][1], axis);
  for (int k = 0; k < 12; ++k) {
    if ((mc::kEdgeCorners[k][0] == a && mc::kEdgeCorners[k][1] == b) ||
        (mc::kEdgeCorners[k][0] == b && mc::kEdgeCorners[k][1] == a)) {
      return k;
    }
  }
  return -1;
}

// The table built into the library is the rules' own: every entry equals
// build_case() for its case and decisions, each in its own slot, and every
// slot is some entry's.
TEST(CaseTable, TheGeneratedDataIsBuildCasesForEveryEntry) {
  const CaseTable& table = CaseTable::instance();
  std::set<std::size_t> slots;
  for (int c = 0; c < 256; ++c) {
    ASSERT_EQ(table.ambiguous(c), mc::ambiguous_faces(c)) << "case " << c;
    for (int m = 0; m < 64; ++m) {
      const CaseEntry& e = table.entry(c, m);
      // Decisions on faces that are not ambiguous are ignored.
      ASSERT_EQ(&e, &table.entry(c, m & table.ambiguous(c))) << "case " << c << " mask " << m;
      if (m & ~table.ambiguous(c)) continue;
      ASSERT_TRUE(e == mc::build_case(c, m)) << "case " << c << " mask " << m;
      ASSERT_TRUE(slots.insert(table.index_of(e)).second) << "case " << c << " mask " << m;
    }
  }
  EXPECT_EQ(slots.size(), table.size());
  EXPECT_EQ(*slots.rbegin() + 1, table.size());
}

TEST(CaseTable, AJoinMasksRankIsTheInverseOfTheMaskOfThatRank) {
  for (unsigned faces = 0; faces < 64; ++faces) {
    std::set<int> ranks;
    for (unsigned m = 0; m < 64; ++m) {
      if (m & ~faces) continue;
      const int rank = mc::join_mask_rank(m, faces);
      EXPECT_LT(rank, 1 << std::popcount(faces));
      EXPECT_EQ(mc::join_mask_of_rank(rank, faces), m);
      ranks.insert(rank);
    }
    EXPECT_EQ(int(ranks.size()), 1 << std::popcount(faces));
  }
}

TEST(CaseTable, EveryEntryIsClosedLoopsOverTheCrossedEdges) {
  const CaseTable& table = CaseTable::instance();
  int entries = 0, centered = 0;
  for (int c = 0; c < 256; ++c) {
    for (int m = 0; m < 64; ++m) {
      if (m & ~table.ambiguous(c)) continue;
      ++entries;
      const CaseEntry& e = table.entry(c, m);
      std::multiset<int> used(e.loop_edges.begin(), e.loop_edges.begin() + e.loop_begin[e.loop_count]);
      int triangles = 0;
      for (int edge = 0; edge < 12; ++edge) {
        const bool crossed = corner_in(c, mc::kEdgeCorners[edge][0]) !=
                             corner_in(c, mc::kEdgeCorners[edge][1]);
        ASSERT_EQ(int(used.count(edge)), crossed ? 1 : 0) << "case " << c << " edge " << edge;
        ASSERT_EQ(((e.edge_mask >> edge) & 1) != 0, crossed);
      }
      for (int l = 0; l < e.loop_count; ++l) {
        const int n = e.loop_begin[l + 1] - e.loop_begin[l];
        ASSERT_GE(n, 3);
        const bool center = (e.loop_has_center >> l) & 1;
        triangles += center ? n : n - 2;
        ASSERT_EQ(e.loop_triangle_begin[l + 1] - e.loop_triangle_begin[l], center ? n : n - 2);
        EXPECT_TRUE(corner_in(c, e.loop_in_corner[l]));
        EXPECT_FALSE(corner_in(c, e.loop_out_corner[l]));
        // Consecutive loop vertices lie on a common face: the loop runs on the cube's skin.
        for (int i = 0; i < n; ++i) {
          const int a = e.loop_edges[e.loop_begin[l] + i];
          const int b = e.loop_edges[e.loop_begin[l] + (i + 1) % n];
          ASSERT_GE(common_face(a, b), 0) << "case " << c;
        }
      }
      EXPECT_EQ(e.triangle_count, triangles);
      centered += __builtin_popcount(e.loop_has_center);
      // No triangle side joins two vertices on one face unless the loop runs
      // along it there: the neighbour could draw the same chord (non-manifold).
      std::set<std::pair<int, int>> sides;
      for (int l = 0; l < e.loop_count; ++l) {
        const int n = e.loop_begin[l + 1] - e.loop_begin[l];
        for (int i = 0; i < n; ++i) {
          const int a = e.loop_edges[e.loop_begin[l] + i];
          const int b = e.loop_edges[e.loop_begin[l] + (i + 1) % n];
          sides.insert({std::min(a, b), std::max(a, b)});
        }
      }
      for (int t = 0; t < e.triangle_count; ++t) {
        for (int i = 0; i < 3; ++i) {
          const int a = e.triangles[t][i], b = e.triangles[t][(i + 1) % 3];
          if (a == CaseEntry::kLoopCenter || b == CaseEntry::kLoopCenter) continue;
          if (!sides.count({std::min(a, b), std::max(a, b)})) {
            EXPECT_LT(common_face(a, b), 0) << "case " << c << " mask " << m;
          }
        }
      }
    }
  }
  // 256 cases; each ambiguous face doubles a case's entries.
  int expected = 0;
  for (int c = 0; c < 256; ++c) expected += 1 << __builtin_popcount(table.ambiguous(c));
  EXPECT_EQ(entries, expected);
  EXPECT_GT(entries, 256);
  std::cout << "case table: " << entries << " entries, " << centered
            << " loops fanned around a centroid\n";
}

// The neighbour across a face sees the same face corners and, with the same
// decision, must draw the same segments in the opposite direction: no cracks,
// consistent orientation. Checked for every entry, including decision
// combinations the asymptotic decider rarely produces.
TEST(CaseTable, NeighboursAcrossEveryFaceDrawTheSameSegmentsReversed) {
  const CaseTable& table = CaseTable::instance();
  const int opposite[6] = {1, 0, 3, 2, 5, 4};
  for (int c = 0; c < 256; ++c) {
    for (int m = 0; m < 64; ++m) {
      if (m & ~table.ambiguous(c)) continue;
      const CaseEntry& e = table.entry(c, m);
      for (int f = 0; f < 6; ++f) {
        const int axis = f / 2;
        int mc_case = 0;
        for (int k = 0; k < 8; ++k) {
          if (corner_in(c, k)) mc_case |= 1 << mirror_corner(k, axis);
        }
        int mm = 0;
        for (int g = 0; g < 6; ++g) {
          if ((m >> g) & 1) mm |= 1 << (g / 2 == axis ? opposite[g] : g);
        }
        const CaseEntry& n = table.entry(mc_case, mm);
        std::set<std::pair<int, int>> mine = segments_on_face(e, f), theirs_reversed;
        for (const auto& [a, b] : segments_on_face(n, opposite[f])) {
          theirs_reversed.insert({mirror_edge(b, axis), mirror_edge(a, axis)});
        }
        ASSERT_EQ(mine, theirs_reversed) << "case " << c << " mask " << m << " face " << f;
      }
    }
  }
}

// Every case, every mode: the cube alone in a background-padded field gives a
// closed, consistently oriented surface enclosing positive volume.
TEST(CaseTable, EveryCaseInEveryModeClosesWhenPadded) {
  std::mt19937_64 rng(45);
  std::uniform_real_distribution<double> u(1, 100);
  const double iso = 100;
  for (AmbiguityMode mode : kModes) {
    for (int c = 1; c < 256; ++c) {
      for (int draw = 0; draw < 8; ++draw) {
        std::vector<float> v(8);
        for (int k = 0; k < 8; ++k) {
          const int* o = mc::kCornerOffset[k];
          v[o[0] + 2 * o[1] + 4 * o[2]] = float(corner_in(c, k) ? iso + u(rng) : iso - u(rng));
        }
        const auto mesh = testing::mesh_volume(v, 2, 2, 2, iso, mode);
        ASSERT_EQ(testing::count_bad_edges(mesh), 0) << "case " << c << " mode " << to_string(mode);
        EXPECT_GT(testing::signed_volume(mesh), 0) << "case " << c;
      }
    }
  }
}

// Report, section 4.1 and Fig. 6: corners coded 00101101 (case 45) give the
// triangles {11,10,8}, {8,10,0}, {10,1,0}, {5,4,9}. That is the report's
// smaller-volume configuration (both ambiguous faces separate the in-corners);
// the report lists the triangles with the opposite winding to ours (our
// normals point from in to out).
TEST(CaseTable, ReportWorkedExampleCase45) {
  const int cube_case = 0b00101101;
  ASSERT_EQ(cube_case, 45);
  const CaseTable& table = CaseTable::instance();
  // Two ambiguous faces: -y (corners 0, 5 in) and +x (corners 2, 5 in).
  EXPECT_EQ(table.ambiguous(cube_case), (1 << mc::kFaceMinusY) | (1 << mc::kFacePlusX));
  const CaseEntry& e = table.entry(cube_case, 0);
  const std::vector<std::array<int, 3>> report = {{11, 10, 8}, {8, 10, 0}, {10, 1, 0}, {5, 4, 9}};
  auto canonical = [](std::array<int, 3> t) {
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    return t;
  };
  std::set<std::array<int, 3>> expected, got;
  for (auto t : report) expected.insert(canonical({t[2], t[1], t[0]}));  // reversed winding
  for (int i = 0; i < e.triangle_count; ++i) {
    got.insert(canonical({e.triangles[i][0], e.triangles[i][1], e.triangles[i][2]}));
  }
  EXPECT_EQ(e.triangle_count, 4);
  EXPECT_EQ(got, expected);
  // Joining the in-corners across both faces instead (larger volume) cuts off
  // out-corner 1 (edges 0, 1, 9) and leaves one pentagon around 4, 6, 7.
  const CaseEntry& larger = table.entry(cube_case, table.ambiguous(cube_case));
  EXPECT_EQ(larger.loop_count, 2);
  EXPECT_EQ(larger.triangle_count, 4);
  std::set<std::set<int>> loops;
  for (int l = 0; l < larger.loop_count; ++l) {
    loops.insert(std::set<int>(larger.loop_edges.begin() + larger.loop_begin[l],
                               larger.loop_edges.begin() + larger.loop_begin[l + 1]));
  }
  EXPECT_EQ(loops, (std::set<std::set<int>>{{0, 1, 9}, {4, 5, 8, 10, 11}}));
}

// Larger-volume encloses at least as much as smaller-volume, case by case.
TEST(CaseTable, LargerVolumeEnclosesMoreThanSmallerVolume) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(1, 100);
  for (int c = 1; c < 255; ++c) {
    if (!CaseTable::instance().ambiguous(c)) continue;
    std::vector<float> v(8);
    for (int k = 0; k < 8; ++k) {
      const int* o = mc::kCornerOffset[k];
      v[o[0] + 2 * o[1] + 4 * o[2]] = float(corner_in(c, k) ? 100 + u(rng) : 100 - u(rng));
    }
    const double larger =
        testing::signed_volume(testing::mesh_volume(v, 2, 2, 2, 100, AmbiguityMode::LargerVolume));
    const double smaller =
        testing::signed_volume(testing::mesh_volume(v, 2, 2, 2, 100, AmbiguityMode::SmallerVolume));
    EXPECT_GT(larger, smaller) << "case " << c;
  }
}

}  // namespace
}  // namespace pinhole::processing
