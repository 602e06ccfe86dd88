#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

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

  bool operator==(const CaseEntry&) const = default;
};

// Faces of `cube_case` with two diagonal in-corners and two diagonal out-corners,
// as a bit mask over the faces of cube_geometry.hpp.
std::uint8_t ambiguous_faces(int cube_case);

// Builds the polygons of one configuration from the face rule (see
// case_table.cpp). join_mask bit f set = ambiguous face f joins its in-corners;
// bits of faces that are not ambiguous are ignored.
CaseEntry build_case(int cube_case, int join_mask);

// The table's data, made from build_case() when the library is built
// (case_table_generator.cpp writes it): in the read-only data of the binary,
// nothing to build at start-up, and dense, so that the entries a stack uses
// share a few pages. Case c's entries are kCaseEntries[kCaseFirstEntry[c] +
// r], r < 2^(ambiguous faces), r the rank of the join mask among the subsets
// of kAmbiguousFaces[c] (the mask's bits packed in face order).
namespace generated {
extern const CaseEntry kCaseEntries[];
extern const std::uint16_t kCaseFirstEntry[257];
extern const std::uint8_t kAmbiguousFaces[256];
}  // namespace generated

// The packed rank of `mask` (a subset of `faces`) among faces' subsets.
inline int join_mask_rank(unsigned mask, unsigned faces) {
  int rank = 0;
  for (int bit = 0; faces; faces &= faces - 1, ++bit) {
    rank |= int((mask & faces & (0u - faces)) != 0) << bit;
  }
  return rank;
}
// The inverse: the subset of faces whose rank is `rank`.
inline unsigned join_mask_of_rank(int rank, unsigned faces) {
  unsigned mask = 0;
  for (int bit = 0; faces; faces &= faces - 1, ++bit) {
    if ((rank >> bit) & 1) mask |= faces & (0u - faces);
  }
  return mask;
}

// All 256 configurations x all decisions on their ambiguous faces.
class CaseTable {
 public:
  static const CaseTable& instance() {
    static constexpr CaseTable table;  // (its data: generated::)
    return table;
  }
  const CaseEntry& entry(int cube_case, int join_mask) const {
    const unsigned faces = generated::kAmbiguousFaces[cube_case];
    return generated::kCaseEntries[generated::kCaseFirstEntry[cube_case] +
                                   join_mask_rank(unsigned(join_mask), faces)];
  }
  std::uint8_t ambiguous(int cube_case) const { return generated::kAmbiguousFaces[cube_case]; }
  // Dense index of an entry, e.g. for coverage counts.
  std::size_t index_of(const CaseEntry& e) const {
    return std::size_t(&e - generated::kCaseEntries);
  }
  std::size_t size() const { return generated::kCaseFirstEntry[256]; }
};

}  // namespace pinhole::processing::mc
