#include "support/family_cases.hpp"

#include <algorithm>
#include <cmath>

#include "support/sweep_case.hpp"

namespace pinhole::processing::testing {
namespace {

constexpr double kMargin = 1.2;  // um of background around each object, for the blur

// An ellipsoid as a Body of its own (the field's parts are Bodies).
struct OneEllipsoid final : Body {
  Ellipsoid e;
  bool inside(const std::array<double, 3>& p) const override { return e.normalized_radius(p) < 1; }
  double surface_distance_bound(const std::array<double, 3>& p) const override {
    return std::abs(e.normalized_radius(p) - 1) *
           std::min({e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2]});
  }
};

// One object, its half-extents along x, y, z, and its truth (centre at the origin).
struct Drawn {
  std::unique_ptr<Body> body;
  std::array<double, 3> half{};
  double volume = 0, area = 0;
};

std::array<double, 3> ellipsoid_half_extent(const Ellipsoid& e) {
  std::array<double, 3> h{};
  for (int i = 0; i < 3; ++i) {
    double s2 = 0;
    for (int j = 0; j < 3; ++j) s2 += std::pow(e.rotation[i][j] * e.semi_axes_um[j], 2);
    h[i] = std::sqrt(s2);
  }
  return h;
}

Drawn ellipsoid(std::array<double, 3> semi, std::mt19937_64& rng) {
  auto b = std::make_unique<OneEllipsoid>();
  b->e.semi_axes_um = semi;
  b->e.rotation = random_rotation(rng);
  Drawn d{nullptr, ellipsoid_half_extent(b->e), ellipsoid_volume(semi), ellipsoid_area(semi)};
  d.body = std::move(b);
  return d;
}

Drawn torus(std::mt19937_64& rng, std::uniform_real_distribution<double>& u) {
  auto t = std::make_unique<Torus>();
  t->ring_um = 3 + 2 * u(rng);
  t->tube_um = 1 + u(rng);
  t->rotation = random_rotation(rng);
  Drawn d{nullptr, {t->half_extent_um(0), t->half_extent_um(1), t->half_extent_um(2)},
          t->volume_um3(), t->area_um2()};
  d.body = std::move(t);
  return d;
}

// Two balls of 2-3.5 um whose centres are 45-85 % of the sum of their radii
// apart, in a random direction: a waist narrower than either ball.
Drawn ball_pair(std::mt19937_64& rng, std::uniform_real_distribution<double>& u) {
  auto p = std::make_unique<BallPair>();
  p->radius_a_um = 2 + 1.5 * u(rng);
  p->radius_b_um = 2 + 1.5 * u(rng);
  const double sum = p->radius_a_um + p->radius_b_um;
  const double gap = std::max((0.45 + 0.4 * u(rng)) * sum,
                              std::abs(p->radius_a_um - p->radius_b_um) + 0.5);
  std::normal_distribution<double> n(0, 1);
  std::array<double, 3> dir{n(rng), n(rng), n(rng)};
  const double norm = std::hypot(dir[0], dir[1], dir[2]);
  std::array<double, 3> half{};
  for (int i = 0; i < 3; ++i) {
    dir[std::size_t(i)] /= norm;
    // Centres half the gap either side of the origin along dir.
    p->center_a_um[std::size_t(i)] = -0.5 * gap * dir[std::size_t(i)];
    p->center_b_um[std::size_t(i)] = 0.5 * gap * dir[std::size_t(i)];
    half[std::size_t(i)] = 0.5 * gap * std::abs(dir[std::size_t(i)]) +
                           std::max(p->radius_a_um, p->radius_b_um);
  }
  Drawn d{nullptr, half, p->volume_um3(), p->area_um2()};
  d.body = std::move(p);
  return d;
}

Drawn draw(Family family, std::mt19937_64& rng, std::uniform_real_distribution<double>& u) {
  switch (family) {
    case Family::Tori: return torus(rng, u);
    case Family::BallPairs: return ball_pair(rng, u);
    case Family::SmallBalls: {
      const double r = 1 + u(rng);
      return ellipsoid({r, r, r}, rng);
    }
    case Family::Bead: return ellipsoid({7.5, 7.5, 7.5}, rng);
    case Family::Ellipsoids: {
      const double shortest = 2 + u(rng), ratio = 1 + 2 * u(rng);
      return ellipsoid({shortest * ratio, shortest * (1 + (ratio - 1) * u(rng)), shortest}, rng);
    }
    case Family::Fields: break;
  }
  return {};
}

// Moves a drawn body's centre to c (the bodies are drawn about the origin).
void place(Body& body, const std::array<double, 3>& c) {
  if (auto* e = dynamic_cast<OneEllipsoid*>(&body)) e->e.center_um = c;
  if (auto* t = dynamic_cast<Torus*>(&body)) t->center_um = c;
  if (auto* p = dynamic_cast<BallPair*>(&body)) {
    for (int i = 0; i < 3; ++i) {
      p->center_a_um[std::size_t(i)] += c[std::size_t(i)];
      p->center_b_um[std::size_t(i)] += c[std::size_t(i)];
    }
  }
}

}  // namespace

const char* family_name(Family family) {
  switch (family) {
    case Family::Tori: return "tori (ring 3-5 um, tube 1-2 um)";
    case Family::BallPairs: return "two overlapping balls (2-3.5 um)";
    case Family::SmallBalls: return "balls of 1-2 um radius";
    case Family::Bead: return "bead 15 um";
    case Family::Ellipsoids: return "ellipsoids <= 3:1 (2-3 um)";
    case Family::Fields: return "fields: torus + ball pair + ellipsoid";
  }
  return "";
}

FamilyCase family_case(Family family, int index, double photons_lo, double photons_hi) {
  std::mt19937_64 rng(7000 + 100 * std::uint64_t(family) + std::uint64_t(index));
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Drawn> drawn;
  if (family == Family::Fields) {
    for (Family f : {Family::Tori, Family::BallPairs, Family::Ellipsoids}) drawn.push_back(draw(f, rng, u));
  } else {
    drawn.push_back(draw(family, rng, u));
  }
  FamilyCase c;
  PhantomSpec& spec = c.spec;
  spec.step_z_um = index % 2 == 0 ? 0.2622 : 0.1311;
  spec.psf_sigma_xy_um = kSweepPsfXy;
  spec.psf_sigma_z_um = kSweepPsfZ;
  spec.supersampling = 3;
  if (photons_hi > 0) {
    spec.photons_at_plateau = photons_lo + (photons_hi - photons_lo) * u(rng);
    spec.excess_noise_factor = 1.2;  // PMT
    // The gain a microscopist sets for so few photons: the plateau's mean at
    // under half the range, so that its shot noise (sd about 40 % of the mean
    // at 7 photons) rarely clips; at 250 of 255 half the plateau would.
    spec.plateau = 120;
    spec.noise_seed = 500 + 100 * std::uint64_t(family) + std::uint64_t(index);
  }
  // Cells side by side along x, each the object's box plus the margin.
  double x = 0, height = 0, depth = 0;
  for (const Drawn& d : drawn) {
    height = std::max(height, 2 * (d.half[1] + kMargin));
    depth = std::max(depth, 2 * (d.half[2] + kMargin));
  }
  for (Drawn& d : drawn) {
    const double w = 2 * (d.half[0] + kMargin);
    // A random sub-voxel offset, so the grid cuts each object differently.
    const std::array<double, 3> centre{x + 0.5 * w + u(rng) * spec.pixel_x_um,
                                       0.5 * height + u(rng) * spec.pixel_y_um,
                                       0.5 * depth + u(rng) * spec.step_z_um};
    place(*d.body, centre);
    c.truth.push_back({centre, d.volume, d.area, x, x + w});
    c.bodies.push_back(std::move(d.body));
    x += w;
  }
  spec.width = int(std::ceil(x / spec.pixel_x_um)) + 2;
  spec.height = int(std::ceil(height / spec.pixel_y_um)) + 2;
  spec.depth = int(std::ceil(depth / spec.step_z_um)) + 2;
  return c;
}

}  // namespace pinhole::processing::testing
