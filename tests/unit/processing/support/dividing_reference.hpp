#pragma once

// Dividing cubes the slow way, for the measurer's tests: every smallest cube
// of the stack decided by its own centre (trilinear interpolant >= iso), its
// faces counted one by one, objects by flood fill over face neighbours. No
// octree, no runs, no slabs: what the measurer must equal.

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "dividing/cube_octree.hpp"

namespace pinhole::processing::testing {

struct ReferenceObject {
  double volume = 0, area = 0;
  std::array<double, 3> moment{};
  std::array<double, 3> lo{kFar, kFar, kFar}, hi{-kFar, -kFar, -kFar};
  std::uint64_t voxels = 0;
  bool border = false;
  static constexpr double kFar = std::numeric_limits<double>::infinity();
};

// samples[k][x + width * y]; z_um per slice (already scaled).
inline std::vector<ReferenceObject> dividing_reference(
    const std::vector<std::vector<std::uint16_t>>& samples, int width, int height,
    const std::vector<double>& z_um, double px, double py, double iso, int levels) {
  const int n = 1 << levels;
  const int cols = width - 1, rows = height - 1, slabs = int(samples.size()) - 1;
  const int fx = cols * n, fy = rows * n, fz = slabs * n;
  auto index = [&](int x, int y, int z) {
    return std::size_t(x) + std::size_t(fx) * (y + std::size_t(fy) * z);
  };
  std::vector<char> in(std::size_t(fx) * fy * fz, 0);
  auto corners = [&](int i, int j, int k) {
    dividing::CubeCorners c;
    for (int b = 0; b < 8; ++b) {
      c[b] = samples[k + (b >> 2)]
                    [std::size_t(i + (b & 1)) + std::size_t(width) * (j + ((b >> 1) & 1))];
    }
    return c;
  };
  const double threshold = iso * 8.0 * n * n * n;
  for (int k = 0; k < slabs; ++k) {
    for (int j = 0; j < rows; ++j) {
      for (int i = 0; i < cols; ++i) {
        const auto c = corners(i, j, k);
        for (int w = 0; w < n; ++w) {
          for (int v = 0; v < n; ++v) {
            for (int u = 0; u < n; ++u) {
              const double value = double(dividing::centre_value_scaled(c, n, u, v, w));
              in[index(i * n + u, j * n + v, k * n + w)] = value >= threshold;
            }
          }
        }
      }
    }
  }
  // Labels by flood fill, cubes in scan order, within a cube line (v, w) by
  // line, then u: the order the measurer numbers its objects in.
  std::vector<int> label(in.size(), -1);
  std::vector<ReferenceObject> objects;
  std::vector<std::array<int, 3>> stack;
  auto cell_z = [&](int z, double t) {
    const int k = z / n;
    return z_um[k] + (z_um[k + 1] - z_um[k]) * ((z % n) + t) / n;
  };
  auto visit = [&](int x, int y, int z, int id) {
    ReferenceObject& o = objects[id];
    const int k = z / n;
    const double dz = z_um[k + 1] - z_um[k];
    const double cv = px * py * dz / (double(n) * n * n);
    o.volume += cv;
    const std::array<double, 3> centre{(x + 0.5) / n * px, (y + 0.5) / n * py, cell_z(z, 0.5)};
    for (int a = 0; a < 3; ++a) o.moment[a] += cv * centre[a];
    const std::array<double, 3> lo{double(x) / n * px, double(y) / n * py, cell_z(z, 0)};
    const std::array<double, 3> hi{double(x + 1) / n * px, double(y + 1) / n * py, cell_z(z, 1)};
    for (int a = 0; a < 3; ++a) {
      o.lo[a] = std::min(o.lo[a], lo[a]);
      o.hi[a] = std::max(o.hi[a], hi[a]);
    }
    const double face[3] = {py * dz / (double(n) * n), px * dz / (double(n) * n),
                            px * py / (double(n) * n)};
    const int p[3] = {x, y, z}, size[3] = {fx, fy, fz};
    for (int a = 0; a < 3; ++a) {
      for (int s = -1; s <= 1; s += 2) {
        int q[3] = {p[0], p[1], p[2]};
        q[a] += s;
        if (q[a] < 0 || q[a] >= size[a]) {
          o.area += face[a];
          o.border = true;
        } else if (!in[index(q[0], q[1], q[2])]) {
          o.area += face[a];
        } else if (label[index(q[0], q[1], q[2])] < 0) {
          label[index(q[0], q[1], q[2])] = id;
          stack.push_back({q[0], q[1], q[2]});
        }
      }
    }
  };
  for (int k = 0; k < slabs; ++k) {
    for (int j = 0; j < rows; ++j) {
      for (int i = 0; i < cols; ++i) {
        for (int w = 0; w < n; ++w) {
          for (int v = 0; v < n; ++v) {
            for (int u = 0; u < n; ++u) {
              const std::size_t c = index(i * n + u, j * n + v, k * n + w);
              if (!in[c] || label[c] >= 0) continue;
              const int id = int(objects.size());
              objects.emplace_back();
              label[c] = id;
              stack.push_back({i * n + u, j * n + v, k * n + w});
              while (!stack.empty()) {
                const auto q = stack.back();
                stack.pop_back();
                visit(q[0], q[1], q[2], id);
              }
            }
          }
        }
      }
    }
  }
  // Samples >= iso, each at its canonical cube's corner cell.
  for (int k = 0; k <= slabs; ++k) {
    for (int j = 0; j <= rows; ++j) {
      for (int i = 0; i <= cols; ++i) {
        if (samples[k][std::size_t(i) + std::size_t(width) * j] < iso) continue;
        const int x = i == cols ? fx - 1 : i * n, y = j == rows ? fy - 1 : j * n,
                  z = k == slabs ? fz - 1 : k * n;
        const int id = label[index(x, y, z)];
        if (id >= 0) ++objects[id].voxels;
      }
    }
  }
  return objects;
}

}  // namespace pinhole::processing::testing
