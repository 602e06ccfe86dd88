// The line families' weights and the area rules built on them.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "binary/spherical_voronoi.hpp"
#include "pinhole/processing/binary_area.hpp"

namespace pinhole::processing {

namespace {

using binary::UnitVector;

double dot(const UnitVector& a, const UnitVector& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double step_length_um(const VoxelSize& voxel, const LatticeStep& s) {
  return std::hypot(s.dx * voxel[0], s.dy * voxel[1], s.dz * voxel[2]);
}

UnitVector direction(const VoxelSize& voxel, const LatticeStep& s) {
  const double length = step_length_um(voxel, s);
  return {s.dx * voxel[0] / length, s.dy * voxel[1] / length, s.dz * voxel[2] / length};
}

void check_voxel(const VoxelSize& voxel) {
  for (double d : voxel) {
    if (!(std::isfinite(d) && d > 0))
      throw std::invalid_argument("voxel size must be positive and finite");
  }
}

int family_count(CroftonDirections directions) {
  return directions == CroftonDirections::Lattice13 ? kNeighbourhoodFamilies : kLineFamilies;
}

// E |X . a| |X . b| for X uniform on the unit sphere: (2 / 3 pi) (sqrt(1 - r^2)
// + r asin r), r = |a . b| (a bivariate normal's E|XY|, over E|G|^2 = 3).
double mean_abs_product(const UnitVector& a, const UnitVector& b) {
  const double r = std::min(1.0, std::abs(dot(a, b)));
  return 2 / (3 * std::numbers::pi) * (std::sqrt(1 - r * r) + r * std::asin(r));
}

// Solves the small dense system m x = rhs (Gaussian elimination, partial pivoting).
std::vector<double> solve(std::vector<std::vector<double>> m, std::vector<double> rhs) {
  const std::size_t n = rhs.size();
  for (std::size_t col = 0; col < n; ++col) {
    std::size_t pivot = col;
    for (std::size_t r = col + 1; r < n; ++r) {
      if (std::abs(m[r][col]) > std::abs(m[pivot][col])) pivot = r;
    }
    std::swap(m[col], m[pivot]);
    std::swap(rhs[col], rhs[pivot]);
    for (std::size_t r = col + 1; r < n; ++r) {
      const double f = m[r][col] / m[col][col];
      for (std::size_t c = col; c < n; ++c) m[r][c] -= f * m[col][c];
      rhs[r] -= f * rhs[col];
    }
  }
  std::vector<double> x(n);
  for (std::size_t r = n; r-- > 0;) {
    double s = rhs[r];
    for (std::size_t c = r + 1; c < n; ++c) s -= m[r][c] * x[c];
    x[r] = s / m[r][r];
  }
  return x;
}

// The mean-square error of planes is 4 w'Gw - 2 sum(w) + 1 with G the mean
// products above; with sum(w) = 1 its minimum is w = G^-1 1 / (1'G^-1 1). A
// family whose weight comes out negative is dropped and the rest re-solved.
FamilyWeights mean_square_weights(const VoxelSize& voxel, int families) {
  std::vector<int> used(families);
  for (int i = 0; i < families; ++i) used[i] = i;
  while (true) {
    const std::size_t n = used.size();
    std::vector<std::vector<double>> gram(n, std::vector<double>(n));
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        gram[i][j] = mean_abs_product(direction(voxel, line_families()[used[i]]),
                                      direction(voxel, line_families()[used[j]]));
      }
    }
    const std::vector<double> x = solve(gram, std::vector<double>(n, 1.0));
    double sum = 0;
    for (double v : x) sum += v;
    const auto most_negative = std::min_element(x.begin(), x.end());
    if (*most_negative >= 0) {
      FamilyWeights w{};
      for (std::size_t i = 0; i < n; ++i) w[used[i]] = x[i] / sum;
      return w;
    }
    used.erase(used.begin() + (most_negative - x.begin()));
  }
}

// A family stands for its direction and the opposite one: its weight is the
// two Voronoi cells' share of the sphere.
FamilyWeights voronoi_weights(const VoxelSize& voxel, int families) {
  std::vector<UnitVector> points;
  for (int i = 0; i < families; ++i) {
    const UnitVector u = direction(voxel, line_families()[i]);
    points.push_back(u);
    points.push_back({-u[0], -u[1], -u[2]});
  }
  const std::vector<double> areas = binary::spherical_voronoi_areas(points);
  FamilyWeights w{};
  for (int i = 0; i < families; ++i)
    w[i] = (areas[2 * i] + areas[2 * i + 1]) / (4 * std::numbers::pi);
  return w;
}

}  // namespace

const std::array<LatticeStep, kLineFamilies>& line_families() {
  // clang-format off
  static const std::array<LatticeStep, kLineFamilies> families{{
      // The 3x3x3 neighbourhood: axes, face diagonals, body diagonals.
      {1, 0, 0}, {0, 1, 0}, {0, 0, 1},
      {1, 1, 0}, {-1, 1, 0}, {1, 0, 1}, {-1, 0, 1}, {0, 1, 1}, {0, -1, 1},
      {1, 1, 1}, {-1, 1, 1}, {1, -1, 1}, {-1, -1, 1},
      // Steps of two voxels across x or y, within a slice or to the next one.
      {2, 1, 0}, {-2, 1, 0}, {1, 2, 0}, {-1, 2, 0},
      {2, 0, 1}, {-2, 0, 1}, {0, 2, 1}, {0, -2, 1},
      {2, 1, 1}, {-2, 1, 1}, {2, -1, 1}, {-2, -1, 1},
      {1, 2, 1}, {-1, 2, 1}, {1, -2, 1}, {-1, -2, 1},
      {2, 2, 1}, {-2, 2, 1}, {2, -2, 1}, {-2, -2, 1},
  }};
  // clang-format on
  return families;
}

FamilyWeights crofton_weights(const VoxelSize& voxel_um, CroftonDirections directions,
                              CroftonWeights weights) {
  check_voxel(voxel_um);
  const int families = family_count(directions);
  return weights == CroftonWeights::Voronoi ? voronoi_weights(voxel_um, families)
                                            : mean_square_weights(voxel_um, families);
}

double crofton_rms_plane_error(const VoxelSize& voxel_um, const FamilyWeights& weights) {
  check_voxel(voxel_um);
  double quadratic = 0, sum = 0;
  for (int i = 0; i < kLineFamilies; ++i) {
    sum += weights[i];
    for (int j = 0; j < kLineFamilies; ++j) {
      if (weights[i] == 0 || weights[j] == 0) continue;
      quadratic += weights[i] * weights[j] *
                   mean_abs_product(direction(voxel_um, line_families()[i]),
                                    direction(voxel_um, line_families()[j]));
    }
  }
  return std::sqrt(std::max(0.0, 4 * quadratic - 2 * sum + 1));
}

double crofton_plane_error(const VoxelSize& voxel_um, const FamilyWeights& weights,
                           const std::array<double, 3>& normal) {
  check_voxel(voxel_um);
  double projected = 0;
  for (int i = 0; i < kLineFamilies; ++i) {
    projected += weights[i] * std::abs(dot(normal, direction(voxel_um, line_families()[i])));
  }
  return 2 * projected - 1;
}

PlaneErrorRange crofton_plane_error_range(const VoxelSize& voxel_um, const FamilyWeights& weights) {
  check_voxel(voxel_um);
  std::vector<UnitVector> u;
  std::vector<double> w;
  for (int i = 0; i < kLineFamilies; ++i) {
    if (weights[i] == 0) continue;
    u.push_back(direction(voxel_um, line_families()[i]));
    w.push_back(weights[i]);
  }
  const std::size_t n = u.size();
  auto error = [&](const UnitVector& normal) {
    double h = 0;
    for (std::size_t i = 0; i < n; ++i) h += w[i] * std::abs(dot(normal, u[i]));
    return 2 * h - 1;
  };
  // The zonotope's vertex of the cell holding `normal`: sum_i sign(normal . u_i) w_i u_i.
  auto cell_error = [&](const UnitVector& normal) {
    UnitVector v{0, 0, 0};
    for (std::size_t i = 0; i < n; ++i) {
      const double s = dot(normal, u[i]) >= 0 ? w[i] : -w[i];
      for (int a = 0; a < 3; ++a) v[a] += s * u[i][a];
    }
    return 2 * std::sqrt(dot(v, v)) - 1;
  };
  PlaneErrorRange range{1, -1, {}};
  constexpr int kAround = 360;  // cells sampled around each vertex, one a degree
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const UnitVector c{u[i][1] * u[j][2] - u[i][2] * u[j][1],
                         u[i][2] * u[j][0] - u[i][0] * u[j][2],
                         u[i][0] * u[j][1] - u[i][1] * u[j][0]};
      const double length = std::sqrt(dot(c, c));
      const UnitVector vertex{c[0] / length, c[1] / length, c[2] / length};
      const double e = error(vertex);  // the same at the opposite vertex
      if (e < range.lowest) range.lowest = e, range.lowest_normal = vertex;
      const UnitVector t1{u[i][1] * vertex[2] - u[i][2] * vertex[1],
                          u[i][2] * vertex[0] - u[i][0] * vertex[2],
                          u[i][0] * vertex[1] - u[i][1] * vertex[0]};
      const double l1 = std::sqrt(dot(t1, t1));
      const UnitVector a{t1[0] / l1, t1[1] / l1, t1[2] / l1};
      const UnitVector b{u[i][0], u[i][1], u[i][2]};  // vertex, a, b: orthonormal
      for (int k = 0; k < kAround; ++k) {
        const double phi = 2 * std::numbers::pi * (k + 0.5) / kAround;
        const double ca = 1e-6 * std::cos(phi), cb = 1e-6 * std::sin(phi);
        range.highest = std::max(range.highest, cell_error({vertex[0] + ca * a[0] + cb * b[0],
                                                            vertex[1] + ca * a[1] + cb * b[1],
                                                            vertex[2] + ca * a[2] + cb * b[2]}));
      }
    }
  }
  return range;
}

AreaRule crofton_area_rule(const VoxelSize& voxel_um, CroftonDirections directions,
                           CroftonWeights weights) {
  const FamilyWeights w = crofton_weights(voxel_um, directions, weights);
  const double voxel_volume = voxel_um[0] * voxel_um[1] * voxel_um[2];
  AreaRule rule{};
  for (int i = 0; i < kLineFamilies; ++i) {
    rule[i] = 2 * w[i] * voxel_volume / step_length_um(voxel_um, line_families()[i]);
  }
  return rule;
}

AreaRule exposed_faces_area_rule(const VoxelSize& voxel_um) {
  check_voxel(voxel_um);
  AreaRule rule{};
  rule[0] = voxel_um[1] * voxel_um[2];
  rule[1] = voxel_um[0] * voxel_um[2];
  rule[2] = voxel_um[0] * voxel_um[1];
  return rule;
}

std::string_view to_string(BinaryAreaMethod method) {
  return method == BinaryAreaMethod::ExposedFaces ? "faces" : "crofton";
}

std::optional<BinaryAreaMethod> parse_binary_area_method(std::string_view text) {
  if (text == "crofton") return BinaryAreaMethod::Crofton;
  if (text == "faces") return BinaryAreaMethod::ExposedFaces;
  return std::nullopt;
}

AreaRule area_rule(const VoxelSize& voxel_um, BinaryAreaMethod method) {
  return method == BinaryAreaMethod::ExposedFaces
             ? exposed_faces_area_rule(voxel_um)
             : crofton_area_rule(voxel_um, CroftonDirections::Lattice33,
                                 CroftonWeights::MeanSquare);
}

}  // namespace pinhole::processing
