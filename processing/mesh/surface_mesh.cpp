// Selecting one object's triangles and checking that a mesh is watertight.
#include <algorithm>
#include <limits>
#include <unordered_map>

#include "pinhole/processing/surface_mesh.hpp"

namespace pinhole::processing {

SurfaceMesh select_object(const SurfaceMesh& mesh, int object_id) {
  SurfaceMesh out;
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> renumbered(mesh.vertices.size(), kUnused);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (mesh.triangle_object[t] != object_id) continue;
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
    out.triangle_object.push_back(object_id);
  }
  return out;
}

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
