#include "binary/spherical_voronoi.hpp"

#include <cmath>
#include <stdexcept>

namespace pinhole::processing::binary {

namespace {

double dot(const UnitVector& a, const UnitVector& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

UnitVector cross(const UnitVector& a, const UnitVector& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

UnitVector normalised(const UnitVector& a) {
  const double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

struct Point2 {
  double x, y;
};

// Keeps the part of a convex polygon where c + gx x + gy y >= 0.
std::vector<Point2> clip(const std::vector<Point2>& polygon, double c, double gx, double gy) {
  std::vector<Point2> out;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 a = polygon[i], b = polygon[(i + 1) % n];
    const double fa = c + gx * a.x + gy * a.y, fb = c + gx * b.x + gy * b.y;
    if (fa >= 0) out.push_back(a);
    if ((fa >= 0) != (fb >= 0)) {
      const double t = fa / (fa - fb);
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    }
  }
  return out;
}

// Solid angle of the spherical triangle (a, b, c) (Van Oosterom and Strackee).
double triangle_solid_angle(const UnitVector& a, const UnitVector& b, const UnitVector& c) {
  const double triple = dot(a, cross(b, c));
  return 2 * std::atan2(std::abs(triple), 1 + dot(a, b) + dot(b, c) + dot(c, a));
}

}  // namespace

std::vector<double> spherical_voronoi_areas(const std::vector<UnitVector>& points) {
  // Each cell is clipped in the gnomonic projection about its point (the
  // tangent plane, where great circles are straight lines), starting from a
  // square reaching 80 degrees out.
  const double reach = std::tan(80.0 * std::acos(-1.0) / 180.0);
  std::vector<double> areas;
  areas.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const UnitVector& u = points[i];
    const UnitVector helper = std::abs(u[0]) < 0.6 ? UnitVector{1, 0, 0} : UnitVector{0, 1, 0};
    const UnitVector e1 = normalised(cross(u, helper));
    const UnitVector e2 = cross(u, e1);
    std::vector<Point2> cell{{-reach, -reach}, {reach, -reach}, {reach, reach}, {-reach, reach}};
    for (std::size_t j = 0; j < points.size() && !cell.empty(); ++j) {
      if (j == i) continue;
      const UnitVector& q = points[j];
      if (dot(u, q) >= 1 - 1e-12)
        throw std::invalid_argument("spherical Voronoi: duplicate points");
      // x = u + p1 e1 + p2 e2 is nearer u than q where x . (u - q) >= 0.
      cell = clip(cell, 1 - dot(u, q), -dot(e1, q), -dot(e2, q));
    }
    std::vector<UnitVector> corners;
    for (const Point2& p : cell) {
      if (std::abs(p.x) >= reach * (1 - 1e-9) || std::abs(p.y) >= reach * (1 - 1e-9)) {
        throw std::invalid_argument(
            "spherical Voronoi: a cell reaches past 80 degrees from its point");
      }
      corners.push_back(
          normalised({u[0] + p.x * e1[0] + p.y * e2[0], u[1] + p.x * e1[1] + p.y * e2[1],
                      u[2] + p.x * e1[2] + p.y * e2[2]}));
    }
    double area = 0;
    for (std::size_t k = 0; k < corners.size(); ++k) {
      area += triangle_solid_angle(u, corners[k], corners[(k + 1) % corners.size()]);
    }
    areas.push_back(area);
  }
  return areas;
}

}  // namespace pinhole::processing::binary
