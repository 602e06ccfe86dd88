#include "pinhole/drivers/dye.hpp"

#include <cmath>

#include <fmt/format.h>

namespace pinhole::drivers {

namespace {
// A Gaussian's sigma from its full width at half maximum.
double sigma_of(double fwhm_nm) { return fwhm_nm / (2.0 * std::sqrt(2.0 * std::log(2.0))); }

SpectralBand read_band(const ConfigNode& node) {
  node.allow_only({"peak_nm", "fwhm_nm"});
  SpectralBand band;
  band.peak_nm = node.number_in("peak_nm", 200.0, 1500.0);
  band.fwhm_nm = node.number_in("fwhm_nm", 1.0, 500.0);
  return band;
}
}  // namespace

double SpectralBand::at(double wavelength_nm) const {
  const double d = (wavelength_nm - peak_nm) / sigma_of(fwhm_nm);
  return std::exp(-0.5 * d * d);
}

double SpectralBand::fraction_in(double min_nm, double max_nm) const {
  const double s = sigma_of(fwhm_nm) * std::sqrt(2.0);
  return 0.5 * (std::erf((max_nm - peak_nm) / s) - std::erf((min_nm - peak_nm) / s));
}

std::ostream& operator<<(std::ostream& os, const Dye& d) {
  return os << fmt::format("{} (ex {}nm, em {}nm)", d.name, d.excitation.peak_nm,
                           d.emission.peak_nm);
}

DyeLibrary DyeLibrary::load(const std::filesystem::path& path) {
  return from_config(ConfigNode::load_file(path));
}

DyeLibrary DyeLibrary::from_config(const ConfigNode& root) {
  root.allow_only({"dyes"});
  const ConfigNode dyes = root.child("dyes");
  if (!dyes.is_map() || dyes.keys().empty()) dyes.fail("must map dye names to their spectra");
  DyeLibrary library;
  for (const std::string& name : dyes.keys()) {
    const ConfigNode node = dyes.child(name);
    node.allow_only({"aliases", "excitation", "emission", "brightness", "laser_line_nm",
                     "emission_band_nm"});
    if (library.find(name)) node.fail(fmt::format("names dye '{}' twice", name));
    Dye dye;
    dye.name = name;
    dye.excitation = read_band(node.child("excitation"));
    dye.emission = read_band(node.child("emission"));
    if (dye.emission.peak_nm <= dye.excitation.peak_nm) {
      node.child("emission").child("peak_nm").fail(fmt::format(
          "must be longer than the excitation peak ({} nm): emission is Stokes-shifted",
          dye.excitation.peak_nm));
    }
    dye.brightness = node.has("brightness") ? node.number_in("brightness", 0.001, 100.0) : 1.0;
    dye.laser_line_nm = node.has("laser_line_nm") ? node.number_in("laser_line_nm", 200, 1500) : 0;
    if (auto band = node.optional_child("emission_band_nm")) {
      const auto range = band->as_numbers();
      if (range.size() != 2 || !(range[0] < range[1])) {
        band->fail("must be [min, max] with min < max");
      }
      dye.emission_min_nm = range[0];
      dye.emission_max_nm = range[1];
    }
    if (auto aliases = node.optional_child("aliases")) {
      for (const ConfigNode& a : aliases->elements()) {
        const std::string alias = a.as_string();
        if (library.find(alias) || alias == name) a.fail(fmt::format("'{}' is already a dye name or alias", alias));
        dye.aliases.push_back(alias);
      }
    }
    for (const std::string& alias : dye.aliases) library.alias_to_name_[alias] = name;
    library.dyes_.emplace(name, std::move(dye));
  }
  return library;
}

const Dye* DyeLibrary::find(const std::string& name) const {
  auto it = dyes_.find(name);
  if (it != dyes_.end()) return &it->second;
  auto alias = alias_to_name_.find(name);
  return alias == alias_to_name_.end() ? nullptr : &dyes_.at(alias->second);
}

}  // namespace pinhole::drivers
