#pragma once

// Test helper: meshes a whole small volume with the slab polygoniser (padded
// by background all round) and welds vertices by grid edge, so closure and
// orientation can be checked edge by edge.

#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "measure/case_table.hpp"
#include "measure/slab_polygonizer.hpp"

namespace pinhole::processing::testing {

struct WeldedMesh {
  std::vector<std::array<std::uint64_t, 3>> triangles;  // vertex = global edge key
  std::map<std::uint64_t, mc::Vec3> position;
  std::vector<std::size_t> entries_used;  // CaseTable::index_of for every loop
};

// values: w x h x d, x fastest; z spacing 1, pixel 1.
inline WeldedMesh mesh_volume(const std::vector<float>& values, int w, int h, int d, double iso,
                              AmbiguityMode mode, VertexMode vertices = VertexMode::Exact) {
  const int pw = w + 2, ph = h + 2, pd = d + 2;
  // Slices 0 and pd - 1 are the virtual background slices beyond the volume.
  std::vector<mc::SliceSamples> slice(pd);
  std::vector<mc::SliceMask> in(pd);
  for (int z = 0; z < pd; ++z) {
    slice[z].width = w;
    slice[z].height = h;
    slice[z].type = mc::SliceSamples::Type::F32;
    slice[z].pad = double(float(iso - 1.0));
    if (z == 0 || z == pd - 1) {
      in[z].clear(pw, ph);
    } else {
      slice[z].data = values.data() + std::size_t(z - 1) * w * h;
      in[z].classify(slice[z], iso);
    }
  }
  WeldedMesh mesh;
  const auto& table = mc::CaseTable::instance();
  for (int s = 0; s + 1 < pd; ++s) {
    mc::SlabInput input;
    input.lower = slice[s];
    input.upper = slice[s + 1];
    input.lower_in = &in[s];
    input.upper_in = &in[s + 1];
    input.z_lower_um = s;
    input.z_upper_um = s + 1;
    input.iso = iso;
    input.ambiguity = mode;
    input.vertices = vertices;
    mc::polygonize_slab(
        input,
        [&](const mc::CubeLoop& loop) {
          mesh.entries_used.push_back(table.index_of(*loop.entry));
          auto key = [&](int e) -> std::uint64_t {
            if (e == mc::CaseEntry::kLoopCenter) {  // cube-owned: never shared
              const std::uint64_t cube = (std::uint64_t(s) * ph + loop.cube_y) * pw + loop.cube_x;
              return (1ull << 63) | (cube * 4 + loop.loop);
            }
            const int lo = mc::kEdgeCorners[e][0];
            const std::uint64_t gx = loop.cube_x + mc::kCornerOffset[lo][0];
            const std::uint64_t gy = loop.cube_y + mc::kCornerOffset[lo][1];
            const std::uint64_t gz = s + mc::kCornerOffset[lo][2];
            return ((gz * ph + gy) * pw + gx) * 3 + mc::edge_axis(e);
          };
          for (int t = loop.entry->loop_triangle_begin[loop.loop];
               t < loop.entry->loop_triangle_begin[loop.loop + 1]; ++t) {
            const auto& tri = loop.entry->triangles[t];
            std::array<std::uint64_t, 3> k{key(tri[0]), key(tri[1]), key(tri[2])};
            for (int i = 0; i < 3; ++i) mesh.position[k[i]] = (*loop.vertex)[tri[i]];
            mesh.triangles.push_back(k);
          }
        },
        [](int, int, int, bool) {});
  }
  return mesh;
}

// Every undirected edge used by exactly two triangles, once in each direction.
// Returns the number of offending edges (0 = closed and consistently oriented).
inline int count_bad_edges(const WeldedMesh& mesh) {
  std::map<std::pair<std::uint64_t, std::uint64_t>, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int i = 0; i < 3; ++i) ++directed[{t[i], t[(i + 1) % 3]}];
  }
  int bad = 0;
  for (const auto& [e, count] : directed) {
    const auto back = directed.find({e.second, e.first});
    if (count != 1 || back == directed.end() || back->second != 1) ++bad;
  }
  return bad;
}

inline double signed_volume(const WeldedMesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles) {
    const mc::Vec3 &a = mesh.position.at(t[0]), &b = mesh.position.at(t[1]),
                   &c = mesh.position.at(t[2]);
    v += (a.x * (b.y * c.z - b.z * c.y) + a.y * (b.z * c.x - b.x * c.z) +
          a.z * (b.x * c.y - b.y * c.x)) /
         6.0;
  }
  return v;
}

}  // namespace pinhole::processing::testing
