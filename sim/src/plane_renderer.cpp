#include "pinhole/sim/plane_renderer.hpp"

#include <algorithm>
#include <cmath>

#include "pinhole/sim/spectra.hpp"

namespace pinhole::sim {

double channel_efficiency(const drivers::Dye& dye, const drivers::LightPathSettings& light) {
  return dye.brightness * excitation_efficiency(dye.excitation, light.laser_line_nm) *
         emission_fraction(dye.emission, light.emission_min_nm, light.emission_max_nm) *
         (light.laser_power_pct / 100.0);
}

double excitation_dose(const drivers::Dye& dye, const drivers::LightPathSettings& light,
                       double dwell_us) {
  return (light.laser_power_pct / 100.0) * excitation_efficiency(dye.excitation, light.laser_line_nm) *
         dwell_us;
}

PlaneRenderer::PlaneRenderer(const Specimen& specimen, const drivers::DyeLibrary& dyes,
                             const Optics& optics)
    : specimen_(specimen), dyes_(dyes), optics_(optics) {
  for (const SpecimenObject& object : specimen.objects) {
    const int base = static_cast<int>(surfaces_.size());
    for (const Surface& s : object.surfaces) surfaces_.push_back(&s);
    for (const Compartment& c : object.compartments) {
      for (const DyeAmount& d : c.dyes) {
        // Shared boundaries of the same dye telescope: merge their coefficients.
        auto add = [&](int surface, double coefficient) {
          for (Term& t : terms_) {
            if (t.surface == surface && t.dye == d.dye) {
              t.coefficient += coefficient;
              return;
            }
          }
          terms_.push_back({surface, d.dye, coefficient});
        };
        add(base + c.outer, d.concentration);
        if (c.inner >= 0) add(base + c.inner, -d.concentration);
      }
    }
  }
  std::erase_if(terms_, [](const Term& t) { return t.coefficient == 0.0; });
}

PsfWidths PlaneRenderer::psf(const std::string& dye, double laser_line_nm) const {
  const drivers::Dye* d = dyes_.find(dye);
  return psf_widths(optics_.objective, optics_.pinhole_au, laser_line_nm, d->emission.peak_nm);
}

std::shared_ptr<const PlaneRenderer::Blurs> PlaneRenderer::blurs_for(const std::string& dye,
                                                                     double laser_line_nm) const {
  std::lock_guard lock(cache_mutex_);
  auto& slot = cache_[{dye, laser_line_nm}];
  if (!slot) {
    const PsfSigmas sigmas = psf_sigmas_true(optics_.objective, psf(dye, laser_line_nm));
    auto blurs = std::make_shared<Blurs>();
    blurs->reserve(surfaces_.size());
    for (const Surface* s : surfaces_) {
      blurs->emplace_back(s->centre_um, s->rotation, s->semi_axes_um, sigmas);
    }
    slot = blurs;
  }
  return slot;
}

std::vector<float> PlaneRenderer::render(double z, const drivers::LightPathSettings& light,
                                         const drivers::Roi& roi, double dwell_us,
                                         double photons_per_us,
                                         const std::map<std::string, double>& remaining) const {
  const double depth = std::max(0.0, z - optics_.objective.coverslip_z_um);
  const double attenuation = std::exp(-optics_.objective.attenuation_per_um * depth);
  const double background = specimen_.background_photons_per_us * dwell_us * (light.laser_power_pct / 100.0);
  std::vector<double> sum(std::size_t{roi.width} * roi.height, background);
  const double pixel = optics_.pixel_um;
  for (const std::string& dye_name : specimen_.dyes()) {
    const drivers::Dye* dye = dyes_.find(dye_name);
    auto left = remaining.find(dye_name);
    const double fraction = left == remaining.end() ? 1.0 : left->second;
    const double amplitude =
        photons_per_us * dwell_us * channel_efficiency(*dye, light) * fraction * attenuation;
    if (!(amplitude > 1e-9)) continue;
    const auto blurs = blurs_for(dye_name, light.laser_line_nm);
    for (const Term& term : terms_) {
      if (term.dye != dye_name) continue;
      const BlurredEllipsoid& blur = (*blurs)[term.surface];
      const Surface& surface = *surfaces_[term.surface];
      const double grow = 1.0 + std::abs(surface.perturbation.amplitude);
      const Vec3& c = blur.centre_um();
      const Vec3 reach = grow * blur.reach_um();
      if (std::abs(z - c[2]) > reach[2]) continue;
      // Pixel rectangle (full-field indices) the term can reach, clipped to the ROI.
      const long long i0 = std::max<long long>(roi.x, static_cast<long long>(std::ceil((c[0] - reach[0]) / pixel)));
      const long long i1 = std::min<long long>(roi.x + roi.width - 1, static_cast<long long>(std::floor((c[0] + reach[0]) / pixel)));
      const long long j0 = std::max<long long>(roi.y, static_cast<long long>(std::ceil((c[1] - reach[1]) / pixel)));
      const long long j1 = std::min<long long>(roi.y + roi.height - 1, static_cast<long long>(std::floor((c[1] + reach[1]) / pixel)));
      const double scale = amplitude * term.coefficient;
      const bool irregular = surface.perturbation.amplitude != 0.0;
      for (long long j = j0; j <= j1; ++j) {
        double* row = sum.data() + static_cast<std::size_t>(j - roi.y) * roi.width;
        for (long long i = i0; i <= i1; ++i) {
          const Vec3 p{static_cast<double>(i) * pixel, static_cast<double>(j) * pixel, z};
          const double v = blur.value(p, irregular ? surface.scale_at(p) : 1.0);
          if (v != 0.0) row[i - roi.x] += scale * v;
        }
      }
    }
  }
  return std::vector<float>(sum.begin(), sum.end());
}

}  // namespace pinhole::sim
