// Binary PLY and STL writers for the measured surface.
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "pinhole/processing/surface_mesh.hpp"

namespace pinhole::processing {

namespace {

// Both formats are little-endian on disk whatever the host.
template <class T>
void put_le(std::ostream& out, T value) {
  static_assert(sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4);
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  out.write(reinterpret_cast<const char*>(bytes), sizeof(T));
}

std::array<float, 3> facet_normal(const std::array<float, 3>& a, const std::array<float, 3>& b,
                                  const std::array<float, 3>& c) {
  const double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
  const double v[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(length > 0)) return {0, 0, 0};  // degenerate: a vertex on a grid corner
  return {float(n[0] / length), float(n[1] / length), float(n[2] / length)};
}

}  // namespace

void write_ply(const SurfaceMesh& mesh, std::ostream& out) {
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment pinhole iso-surface, um, normals point out of the objects\n"
      << "element vertex " << mesh.vertices.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "element face " << mesh.triangles.size() << "\n"
      << "property list uchar int vertex_indices\nproperty int object_id\nend_header\n";
  for (const auto& v : mesh.vertices) {
    for (float c : v) put_le(out, c);
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    put_le(out, std::uint8_t(3));
    for (std::uint32_t index : mesh.triangles[t]) put_le(out, std::int32_t(index));
    put_le(out, std::int32_t(mesh.triangle_object[t]));
  }
}

void write_stl(const SurfaceMesh& mesh, std::ostream& out) {
  char header[80] = {};
  std::strncpy(header, "pinhole iso-surface, um", sizeof(header) - 1);
  out.write(header, sizeof(header));
  put_le(out, std::uint32_t(mesh.triangles.size()));
  for (const auto& tri : mesh.triangles) {
    const auto& a = mesh.vertices[tri[0]];
    const auto& b = mesh.vertices[tri[1]];
    const auto& c = mesh.vertices[tri[2]];
    for (float n : facet_normal(a, b, c)) put_le(out, n);
    for (const auto* v : {&a, &b, &c}) {
      for (float x : *v) put_le(out, x);
    }
    put_le(out, std::uint16_t(0));
  }
}

void write_mesh_file(const SurfaceMesh& mesh, const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  const bool ply = ext == ".ply" || ext == ".PLY";
  if (!ply && ext != ".stl" && ext != ".STL") {
    throw std::invalid_argument(path.string() + ": mesh files end in .ply or .stl");
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing: " + std::strerror(errno));
  ply ? write_ply(mesh, out) : write_stl(mesh, out);
  out.flush();
  if (!out) throw std::runtime_error(path.string() + ": write failed: " + std::strerror(errno));
}

}  // namespace pinhole::processing
