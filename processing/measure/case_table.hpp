#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace pinhole::processing::mc {

// The polygons of one cube configuration: closed loops of edge vertices, each
// oriented so that its normal points from the in-side to the out-side, and
// their fan triangulation.
struct CaseEntry {
  static constexpr int kMaxLoops = 4;       // 12 edge vertices, >= 3 per loop
  static constexpr int kMaxTriangles = 12;  // sum of (loop size - 2), or loop size with a center
  // Vertex id of a loop's centroid vertex in `triangles` (ids 0..11 are edges).
  static constexpr int kLoopCenter = 12;

  std::uint8_t loop_count = 0;
  std::uint8_t triangle_count = 0;
  std::array<std::uint8_t, kMaxLoops + 1> loop_begin{};  // into loop_edges
  std::array<std::uint8_t, 12> loop_edges{};
  std::array<std::uint8_t, kMaxLoops> loop_in_corner{};   // an in-corner the loop bounds
  std::array<std::uint8_t, kMaxLoops> loop_out_corner{};  // an out-corner it bounds
  std::array<std::uint8_t, kMaxLoops + 1> loop_triangle_begin{};  // into triangles
  std::array<std::array<std::uint8_t, 3>, kMaxTriangles> triangles{};  // edge ids
  std::uint16_t edge_mask = 0;  // edges that carry a vertex
  std::uint8_t loop_has_center = 0;  // bit l: loop l is fanned around its centroid
};

// Faces of `cube_case` with two diagonal in-corners and two diagonal out-corners,
// as a bit mask over the faces of cube_geometry.hpp.
std::uint8_t ambiguous_faces(int cube_case);

// Builds the polygons of one configuration from the face rule (see
// case_table.cpp). join_mask bit f set = ambiguous face f joins its in-corners;
// bits of faces that are not ambiguous are ignored.
CaseEntry build_case(int cube_case, int join_mask);

// All 256 configurations x all decisions on their ambiguous faces, generated
// once at start-up.
class CaseTable {
 public:
  static const CaseTable& instance();
  const CaseEntry& entry(int cube_case, int join_mask) const {
    return entries_[(cube_case << 6) | (join_mask & ambiguous_[cube_case])];
  }
  std::uint8_t ambiguous(int cube_case) const { return ambiguous_[cube_case]; }
  // Dense index of an entry (case << 6 | join mask), e.g. for coverage counts.
  std::size_t index_of(const CaseEntry& e) const { return std::size_t(&e - entries_.data()); }

 private:
  CaseTable();
  std::vector<CaseEntry> entries_;
  std::array<std::uint8_t, 256> ambiguous_{};
};

}  // namespace pinhole::processing::mc
