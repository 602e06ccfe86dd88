#include "pinhole/sim/truth.hpp"

#include <cmath>
#include <optional>

#include "pinhole/sim/quadrature.hpp"

namespace pinhole::sim {

namespace {

Vec3 unit(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Point of the surface along unit-sphere direction (theta, phi).
Vec3 surface_point(const Surface& s, double theta, double phi) {
  const Vec3 u = unit(theta, phi);
  const double k = s.perturbation.factor(u);
  const Vec3 local{s.semi_axes_um[0] * k * u[0], s.semi_axes_um[1] * k * u[1],
                   s.semi_axes_um[2] * k * u[2]};
  return s.centre_um + s.rotation * local;
}

}  // namespace

SurfaceTruth surface_truth(const Surface& s) {
  SurfaceTruth truth;
  const double det = s.semi_axes_um[0] * s.semi_axes_um[1] * s.semi_axes_um[2];
  const bool sphere = s.perturbation.amplitude == 0.0 && s.semi_axes_um[0] == s.semi_axes_um[1] &&
                      s.semi_axes_um[1] == s.semi_axes_um[2];
  if (sphere) {
    const double r = s.semi_axes_um[0];
    return {4.0 / 3.0 * M_PI * r * r * r, 4.0 * M_PI * r * r, s.centre_um};
  }
  // Gauss-Legendre in theta, trapezoid (spectral for periodic integrands) in phi.
  // The integrands are smooth, so a few hundred nodes give ~1e-10 relative accuracy.
  const int n_theta = 160, n_phi = 320;
  const QuadratureRule rule = gauss_legendre(n_theta);
  const double h = 1e-6;
  double volume = 0.0, area = 0.0;
  Vec3 moment{0, 0, 0};
  for (int i = 0; i < n_theta; ++i) {
    const double theta = 0.5 * M_PI * (rule.nodes[i] + 1.0);
    const double wt = 0.5 * M_PI * rule.weights[i];
    for (int j = 0; j < n_phi; ++j) {
      const double phi = 2.0 * M_PI * j / n_phi;
      const double w = wt * 2.0 * M_PI / n_phi;
      const Vec3 u = unit(theta, phi);
      const double k = s.perturbation.factor(u);
      // Star-shaped in the unit-ball frame: V = det * int k^3/3 dOmega, dOmega = sin(theta).
      volume += w * std::sin(theta) * det * k * k * k / 3.0;
      const Vec3 local{s.semi_axes_um[0] * u[0], s.semi_axes_um[1] * u[1],
                       s.semi_axes_um[2] * u[2]};
      moment = moment + (w * std::sin(theta) * det * k * k * k * k / 4.0) * (s.rotation * local);
      Vec3 dt, dp;
      if (s.perturbation.amplitude == 0.0) {
        const Vec3 ut{std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi),
                      -std::sin(theta)};
        const Vec3 up{-std::sin(theta) * std::sin(phi), std::sin(theta) * std::cos(phi), 0.0};
        dt = s.rotation *
             Vec3{s.semi_axes_um[0] * ut[0], s.semi_axes_um[1] * ut[1], s.semi_axes_um[2] * ut[2]};
        dp = s.rotation *
             Vec3{s.semi_axes_um[0] * up[0], s.semi_axes_um[1] * up[1], s.semi_axes_um[2] * up[2]};
      } else {
        dt = (0.5 / h) * (surface_point(s, theta + h, phi) - surface_point(s, theta - h, phi));
        dp = (0.5 / h) * (surface_point(s, theta, phi + h) - surface_point(s, theta, phi - h));
      }
      area += w * norm(cross(dt, dp));
    }
  }
  truth.volume_um3 = volume;
  truth.area_um2 = area;
  truth.centroid_um = s.centre_um + (1.0 / volume) * moment;
  return truth;
}

namespace {

bool same_shape(const RadialPerturbation& a, const RadialPerturbation& b) {
  if (a.amplitude != b.amplitude || a.waves.size() != b.waves.size()) return false;
  for (std::size_t i = 0; i < a.waves.size(); ++i) {
    if (a.waves[i].direction != b.waves[i].direction || a.waves[i].phase != b.waves[i].phase ||
        a.waves[i].weight != b.waves[i].weight)
      return false;
  }
  return true;
}

// The scale s with posed = base scaled by s about its centre and moved, if it is one.
std::optional<double> similarity_scale(const Surface& base, const Surface& posed) {
  if (base.rotation != posed.rotation || !same_shape(base.perturbation, posed.perturbation))
    return std::nullopt;
  const double s = posed.semi_axes_um[0] / base.semi_axes_um[0];
  for (int k = 1; k < 3; ++k) {
    if (std::abs(posed.semi_axes_um[k] - s * base.semi_axes_um[k]) >
        1e-12 * std::abs(posed.semi_axes_um[k]))
      return std::nullopt;
  }
  return s;
}

std::vector<TruthRecord> records(const Specimen& specimen, const SpecimenSurfaceTruths& truths) {
  std::vector<TruthRecord> records;
  for (std::size_t o = 0; o < specimen.objects.size(); ++o) {
    const SpecimenObject& object = specimen.objects[o];
    const std::vector<SurfaceTruth>& surfaces = truths[o];
    for (const Compartment& c : object.compartments) {
      const SurfaceTruth& outer = surfaces[c.outer];
      double volume = outer.volume_um3, area = outer.area_um2;
      Vec3 moment = outer.volume_um3 * outer.centroid_um;
      if (c.inner >= 0) {
        const SurfaceTruth& inner = surfaces[c.inner];
        volume -= inner.volume_um3;
        area += inner.area_um2;
        moment = moment - inner.volume_um3 * inner.centroid_um;
      }
      const Vec3 centroid = (1.0 / volume) * moment;
      for (const DyeAmount& d : c.dyes) {
        records.push_back(
            {object.name, c.name, d.dye, volume, area, {centroid[0], centroid[1], centroid[2]}});
      }
    }
    const SurfaceTruth& whole = surfaces[0];
    records.push_back({object.name,
                       object.union_name,
                       "",
                       whole.volume_um3,
                       whole.area_um2,
                       {whole.centroid_um[0], whole.centroid_um[1], whole.centroid_um[2]}});
  }
  return records;
}

}  // namespace

SpecimenSurfaceTruths surface_truths(const Specimen& specimen) {
  SpecimenSurfaceTruths truths;
  for (const SpecimenObject& object : specimen.objects) {
    std::vector<SurfaceTruth>& surfaces = truths.emplace_back();
    for (const Surface& s : object.surfaces) surfaces.push_back(surface_truth(s));
  }
  return truths;
}

std::vector<TruthRecord> specimen_truth(const Specimen& specimen) {
  return records(specimen, surface_truths(specimen));
}

std::vector<TruthRecord> specimen_truth(const Specimen& posed, const Specimen& base,
                                        const SpecimenSurfaceTruths& base_truths) {
  SpecimenSurfaceTruths truths;
  for (std::size_t o = 0; o < posed.objects.size(); ++o) {
    const std::vector<Surface>& now = posed.objects[o].surfaces;
    const bool same_object =
        o < base.objects.size() && base.objects[o].surfaces.size() == now.size();
    std::vector<SurfaceTruth>& surfaces = truths.emplace_back();
    for (std::size_t k = 0; k < now.size(); ++k) {
      const std::optional<double> s =
          same_object ? similarity_scale(base.objects[o].surfaces[k], now[k]) : std::nullopt;
      if (!s) {
        surfaces.push_back(surface_truth(now[k]));
        continue;
      }
      const SurfaceTruth& b = base_truths[o][k];
      const Vec3& c0 = base.objects[o].surfaces[k].centre_um;
      surfaces.push_back({*s * *s * *s * b.volume_um3, *s * *s * b.area_um2,
                          now[k].centre_um + *s * (b.centroid_um - c0)});
    }
  }
  return records(posed, truths);
}

}  // namespace pinhole::sim
