// Edge curvature (dihedral angles) and the pairing of half-edges across slabs.

#include "measure/edge_curvature.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "measure/mesh_edges.hpp"

namespace pinhole::processing::mc {
namespace {

const std::array<double, 3> kIsotropic{0.01, 0.01, 0.01};

TEST(EdgeCurvature, FlatEdgeHasNone) {
  const auto c = edge_curvature({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 0, 1}, kIsotropic);
  EXPECT_DOUBLE_EQ(c.mean_curvature, 0.0);
  EXPECT_DOUBLE_EQ(c.shift, 0.0);
}

// A cube of side a: 12 right-angle edges, total mean curvature (k1 + k2)
// 12 a pi/2 = 6 pi a; convex edges are positive, the same fold seen from
// the other side (a cavity) negative.
TEST(EdgeCurvature, CubeEdgesGiveTheCubesMeanCurvature) {
  const double a = 2;
  // Edge along x on top of the cube at the +y side: faces +z and +y; the
  // top face, counter-clockwise seen from outside (+z), runs it from
  // (a,a,a) to (0,a,a).
  const auto c = edge_curvature({a, a, a}, {0, a, a}, {0, 0, 1}, {0, 1, 0}, kIsotropic);
  EXPECT_NEAR(12 * c.mean_curvature, 6 * std::numbers::pi * a, 1e-12);
  // Isotropic blur: delta = sigma^2 H, so the shift is sigma^2 (k1+k2)/2.
  EXPECT_NEAR(c.shift, 0.5 * 0.01 * c.mean_curvature, 1e-15);
  // Normals flipped (inward) reverse the orientation of the faces too.
  const auto concave = edge_curvature({0, a, a}, {a, a, a}, {0, 0, -1}, {0, -1, 0}, kIsotropic);
  EXPECT_NEAR(concave.mean_curvature, -c.mean_curvature, 1e-12);
  // The shape operator bends across the edge (in y-z), not along it (x).
  EXPECT_DOUBLE_EQ(c.shape[0], 0.0);
  EXPECT_NEAR(c.shape[1] + c.shape[2], c.mean_curvature, 1e-12);
}

// A fold along z with its normal along +x: blur along the normal or along the
// fold line moves nothing to first order; blur across the fold (y) does.
TEST(EdgeCurvature, ShiftUsesTheTangentialBlurGivenTheNormalOne) {
  const double s = std::sqrt(0.5);
  // Fold along z: faces with normals (s, -s, 0) and (s, s, 0); edge normal +x.
  const Vec3 n1{s, -s, 0}, n2{s, s, 0};
  const auto along_normal = edge_curvature({0, 0, 0}, {0, 0, 1}, n1, n2, {0.04, 0, 0});
  const auto across = edge_curvature({0, 0, 0}, {0, 0, 1}, n1, n2, {0, 0.04, 0});
  const auto along_edge = edge_curvature({0, 0, 0}, {0, 0, 1}, n1, n2, {0, 0, 0.04});
  EXPECT_GT(along_normal.mean_curvature, 0);
  EXPECT_NEAR(along_normal.shift, 0.0, 1e-15);
  EXPECT_NEAR(along_edge.shift, 0.0, 1e-15);
  EXPECT_NEAR(across.shift, 0.5 * 0.04 * across.mean_curvature, 1e-15);
}

TEST(EdgeCurvature, TriangleChordsOfAnEquilateralTriangle) {
  // A/24 sum e e^T: trace = A/24 * 3 L^2.
  const double h = std::sqrt(3.0) / 2;
  const Sym3 t = triangle_chords({0, 0, 0}, {1, 0, 0}, {0.5, h, 0});
  EXPECT_NEAR(t[0] + t[1] + t[2], 0.5 * h / 24 * 3, 1e-15);
  EXPECT_NEAR(t[0], t[1], 1e-15);  // isotropic in its plane
  EXPECT_DOUBLE_EQ(t[2], 0.0);
}

HalfEdge half(std::uint64_t v0, std::uint64_t v1, bool forward, std::uint32_t patch) {
  HalfEdge h;
  h.v0 = v0;
  h.v1 = v1;
  h.forward = forward;
  h.p0 = {0, 0, 0};
  h.p1 = {1, 0, 0};
  h.normal = forward ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
  h.patch = patch;
  return h;
}

TEST(MeshEdges, SlabPairsMatchByName) {
  SlabEdgePairs pairs;
  int calls = 0;
  auto on_pair = [&](const HalfEdge& a, const HalfEdge& b) {
    ++calls;
    EXPECT_TRUE(a.same_edge(b));
    EXPECT_NE(a.forward, b.forward);
  };
  pairs.add(half(1, 2, true, 0), on_pair);
  pairs.add(half(2, 3, true, 0), on_pair);
  pairs.add(half(1, 2, false, 1), on_pair);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(pairs.unpaired(), 1u);
}

TEST(MeshEdges, SliceEdgesPairInNameOrderWhateverTheirOrder) {
  std::vector<HalfEdge> below{half(5, 9, true, 0), half(1, 4, false, 1), half(7, 8, true, 2)};
  std::vector<HalfEdge> above{half(1, 4, true, 3), half(5, 9, false, 4), half(2, 6, true, 5)};
  std::vector<std::uint64_t> seen;
  const std::size_t left = pair_slice_edges(below, above, [&](const HalfEdge& b, const HalfEdge& a) {
    EXPECT_TRUE(b.same_edge(a));
    seen.push_back(b.v0);
    // Symmetric: the convex fold reads the same whichever half comes first.
    const auto c1 = evaluate_edge(b, a, kIsotropic), c2 = evaluate_edge(a, b, kIsotropic);
    EXPECT_EQ(c1.mean_curvature, c2.mean_curvature);
  });
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{1, 5}));
  EXPECT_EQ(left, 2u);  // (7, 8) below and (2, 6) above have no partner
}

}  // namespace
}  // namespace pinhole::processing::mc
