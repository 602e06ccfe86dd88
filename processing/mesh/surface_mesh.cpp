// Selecting one object's triangles and checking that a mesh is watertight.
#include <algorithm>
#include <limits>
#include <unordered_map>

#include "pinhole/processing/surface_mesh.hpp"

namespace pinhole::processing {

namespace {

// Objects share no vertex (a vertex sits between one object's voxel and the
// background), so one renumbering table serves every object.
std::vector<SurfaceMesh> split(const SurfaceMesh& mesh, int only_id) {
  int max_id = only_id;
  if (only_id < 0) {
    max_id = 0;
    for (int id : mesh.triangle_object) max_id = std::max(max_id, id);
  }
  std::vector<SurfaceMesh> parts(std::size_t(max_id) + 1);
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> renumbered(mesh.vertices.size(), kUnused);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int id = mesh.triangle_object[t];
    if (only_id >= 0 ? id != only_id : id < 0) continue;
    SurfaceMesh& out = parts[std::size_t(id)];
    std::array<std::uint32_t, 3> tri{};
    for (int i = 0; i < 3; ++i) {
      std::uint32_t& index = renumbered[mesh.triangles[t][i]];
      if (index == kUnused) {
        index = std::uint32_t(out.vertices.size());
        out.vertices.push_back(mesh.vertices[mesh.triangles[t][i]]);
      }
      tri[i] = index;
    }
    out.triangles.push_back(tri);
    out.triangle_object.push_back(id);
  }
  return parts;
}

}  // namespace

SurfaceMesh select_object(const SurfaceMesh& mesh, int object_id) {
  if (object_id < 0) return {};
  return std::move(split(mesh, object_id)[std::size_t(object_id)]);
}

std::vector<SurfaceMesh> split_by_object(const SurfaceMesh& mesh) { return split(mesh, -1); }

std::size_t open_or_misoriented_edges(const SurfaceMesh& mesh) {
  // Per undirected edge: how often it is run low -> high and high -> low.
  struct Uses {
    int forward = 0, backward = 0;
  };
  std::unordered_map<std::uint64_t, Uses> edges;
  edges.reserve(mesh.triangles.size() * 2);
  for (const auto& tri : mesh.triangles) {
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = tri[i], b = tri[(i + 1) % 3];
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      Uses& uses = edges[key];
      (a < b ? uses.forward : uses.backward) += 1;
    }
  }
  return std::size_t(std::count_if(edges.begin(), edges.end(), [](const auto& entry) {
    return entry.second.forward != 1 || entry.second.backward != 1;
  }));
}

}  // namespace pinhole::processing
