// The measured surface as a mesh: watertight and outward in every mode, the
// same bits for every arrival order, the numbers' own surface, and files that
// say what they hold.

#include "pinhole/processing/surface_mesh.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <set>
#include <sstream>

#include "pinhole/processing/streaming_measurer.hpp"
#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::Phantom;
using testing::PhantomSpec;
using testing::view_of;
using ::testing::HasSubstr;

Ellipsoid ball(double x, double y, double z, double r) {
  Ellipsoid e;
  e.center_um = {x, y, z};
  e.semi_axes_um = {r, r, r};
  return e;
}

// Two blurred objects, a hollow one among them, one cut by the border.
Phantom field(std::uint64_t seed, double photons) {
  PhantomSpec spec;
  spec.width = 44;
  spec.height = 40;
  spec.depth = 30;
  spec.psf_sigma_xy_um = 0.15;
  spec.psf_sigma_z_um = 0.3;
  spec.photons_at_plateau = photons;
  spec.noise_seed = seed;
  std::mt19937_64 rng(seed);
  Ellipsoid e;
  e.center_um = {3.6, 3.9, 3.8};
  e.semi_axes_um = {2.3, 1.6, 1.4};
  e.rotation = testing::random_rotation(rng);
  Ellipsoid cavity = ball(3.6, 3.9, 3.8, 0.7);
  cavity.subtract = true;
  return testing::render(spec, {e, cavity, ball(7.6, 6.9, 6.5, 1.3), ball(0.5, 7.0, 2.0, 0.9)});
}

struct Measured {
  MeasurementResult result;
  SurfaceMesh mesh;
};

Measured measure_with_mesh(const Phantom& ph, MeasureSettings settings, const std::vector<int>& order) {
  settings.keep_mesh = true;
  StreamingMeasurer m(ph.grid, settings);
  for (int k : order) m.push(k, ph.z_um[k], view_of(ph, k));
  return {m.result(), m.mesh()};
}

// Signed volume and area straight from the file's float vertices.
std::pair<double, double> volume_and_area(const SurfaceMesh& mesh) {
  double volume = 0, area = 0;
  for (const auto& t : mesh.triangles) {
    const auto& a = mesh.vertices[t[0]];
    const auto& b = mesh.vertices[t[1]];
    const auto& c = mesh.vertices[t[2]];
    const double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    const double v[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    volume += (a[0] * n[0] + a[1] * n[1] + a[2] * n[2]) / 6.0;
    area += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  return {volume, area};
}

TEST(SurfaceMesh, WatertightAndOutwardInEveryMode) {
  const Phantom ph = field(3, 40);
  for (auto ambiguity : {AmbiguityMode::Asymptotic, AmbiguityMode::LargerVolume, AmbiguityMode::SmallerVolume}) {
    for (auto vertices : {VertexMode::Exact, VertexMode::Midpoint}) {
      MeasureSettings s;
      s.iso = 120;
      s.prefilter = Prefilter::None;  // no blur correction: the mesh holds the numbers
      s.ambiguity = ambiguity;
      s.vertices = vertices;
      const Measured m = measure_with_mesh(ph, s, testing::in_order(ph.grid.depth));
      SCOPED_TRACE(to_string(s));
      ASSERT_FALSE(m.mesh.triangles.empty());
      EXPECT_EQ(open_or_misoriented_edges(m.mesh), 0u);
      ASSERT_GE(m.result.objects.size(), 3u);
      for (const ObjectMeasurement& o : m.result.objects) {
        const SurfaceMesh part = select_object(m.mesh, o.id);
        EXPECT_EQ(open_or_misoriented_edges(part), 0u) << "object " << o.id;
        // Outward normals give the material volume a positive sign; float
        // vertices carry ~1e-7 relative error.
        const auto [volume, area] = volume_and_area(part);
        EXPECT_NEAR(volume, o.volume_um3, 1e-4 * o.volume_um3) << "object " << o.id;
        EXPECT_GE(area, o.area_um2 * (1 - 1e-4)) << "cavity walls add to the outer area";
      }
    }
  }
}

TEST(SurfaceMesh, SameBitsForEveryArrivalOrder) {
  const Phantom ph = field(5, 0);
  MeasureSettings s;
  s.iso = 130;
  s.prefilter = Prefilter::Gaussian3D;
  const Measured forward = measure_with_mesh(ph, s, testing::in_order(ph.grid.depth));
  std::vector<int> order = testing::in_order(ph.grid.depth);
  std::mt19937 rng(17);
  for (int trial = 0; trial < 3; ++trial) {
    std::shuffle(order.begin(), order.end(), rng);
    const Measured shuffled = measure_with_mesh(ph, s, order);
    ASSERT_EQ(shuffled.mesh.vertices.size(), forward.mesh.vertices.size());
    EXPECT_EQ(shuffled.mesh.triangles, forward.mesh.triangles);
    EXPECT_EQ(shuffled.mesh.triangle_object, forward.mesh.triangle_object);
    EXPECT_EQ(std::memcmp(shuffled.mesh.vertices.data(), forward.mesh.vertices.data(),
                          forward.mesh.vertices.size() * sizeof(forward.mesh.vertices[0])),
              0);
  }
}

TEST(SurfaceMesh, SmallObjectsKeepIdZero) {
  const Phantom ph = field(7, 0);
  MeasureSettings s;
  s.iso = 130;
  s.min_object_um3 = 5.0;  // drops the border-cut ball (~1.5 um^3 inside the stack)
  const Measured m = measure_with_mesh(ph, s, testing::in_order(ph.grid.depth));
  ASSERT_GE(m.result.small_objects, 1);
  std::set<int> ids(m.mesh.triangle_object.begin(), m.mesh.triangle_object.end());
  std::set<int> expected{0};
  for (const auto& o : m.result.objects) expected.insert(o.id);
  EXPECT_EQ(ids, expected);
  EXPECT_EQ(open_or_misoriented_edges(select_object(m.mesh, 0)), 0u);
}

TEST(SurfaceMesh, RefusedUnlessKeptAndComplete) {
  const Phantom ph = field(9, 0);
  MeasureSettings s;
  s.iso = 130;
  StreamingMeasurer without(ph.grid, s);
  for (int k = 0; k < ph.grid.depth; ++k) without.push(k, ph.z_um[k], view_of(ph, k));
  EXPECT_THROW(without.mesh(), std::logic_error);
  s.keep_mesh = true;
  StreamingMeasurer partial(ph.grid, s);
  partial.push(0, ph.z_um[0], view_of(ph, 0));
  EXPECT_THROW(partial.mesh(), std::logic_error);
}

// Binary PLY: header counts, then little-endian floats and int lists.
TEST(MeshFiles, PlyHoldsWhatTheMeshHolds) {
  SurfaceMesh tetra;
  tetra.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetra.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  tetra.triangle_object = {1, 1, 1, 1};
  EXPECT_EQ(open_or_misoriented_edges(tetra), 0u);
  EXPECT_NEAR(volume_and_area(tetra).first, 1.0 / 6.0, 1e-7);
  std::ostringstream out;
  write_ply(tetra, out);
  const std::string bytes = out.str();
  const std::string end = "end_header\n";
  const auto body = bytes.find(end);
  ASSERT_NE(body, std::string::npos);
  const std::string header = bytes.substr(0, body);
  EXPECT_THAT(header, HasSubstr("format binary_little_endian 1.0"));
  EXPECT_THAT(header, HasSubstr("element vertex 4\n"));
  EXPECT_THAT(header, HasSubstr("element face 4\n"));
  const std::size_t expected = body + end.size() + 4 * 12 + 4 * (1 + 12 + 4);
  ASSERT_EQ(bytes.size(), expected);
  float x1 = 0;
  std::memcpy(&x1, bytes.data() + body + end.size() + 12, 4);
  EXPECT_EQ(x1, 1.0f);
  const char* face3 = bytes.data() + body + end.size() + 48 + 3 * 17;
  EXPECT_EQ(face3[0], 3);
  std::int32_t last[4];
  std::memcpy(last, face3 + 1, 16);
  EXPECT_EQ(last[0], 1);
  EXPECT_EQ(last[2], 3);
  EXPECT_EQ(last[3], 1);  // object id
}

TEST(MeshFiles, StlHasOneOutwardFacetPerTriangle) {
  SurfaceMesh tetra;
  tetra.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetra.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  tetra.triangle_object = {1, 1, 1, 1};
  std::ostringstream out;
  write_stl(tetra, out);
  const std::string bytes = out.str();
  ASSERT_EQ(bytes.size(), 84u + 4 * 50);
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  EXPECT_EQ(count, 4u);
  float normal[3];
  std::memcpy(normal, bytes.data() + 84, 12);  // facet (0, 2, 1) lies in z = 0, faces -z
  EXPECT_EQ(normal[2], -1.0f);
}

TEST(MeshFiles, RefusesUnknownExtensionAndUnwritablePath) {
  SurfaceMesh empty;
  EXPECT_THROW(write_mesh_file(empty, "/tmp/mesh.obj"), std::invalid_argument);
  try {
    write_mesh_file(empty, "/nonexistent-dir/mesh.ply");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent-dir/mesh.ply"));
  }
}

}  // namespace
}  // namespace pinhole::processing
