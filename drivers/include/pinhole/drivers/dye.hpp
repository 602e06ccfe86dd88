#pragma once
// Fluorophores: what a channel images. Spectra are single Gaussian bands, which
// is what the simulator's bleed-through model and the plan validation need.

#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "pinhole/drivers/config_node.hpp"

namespace pinhole::drivers {

struct SpectralBand {
  double peak_nm = 0.0;
  double fwhm_nm = 0.0;
  // Relative response at `wavelength_nm`, 1 at the peak.
  double at(double wavelength_nm) const;
  // Fraction of the band's area inside [min_nm, max_nm].
  double fraction_in(double min_nm, double max_nm) const;
};

struct Dye {
  std::string name;
  std::vector<std::string> aliases;
  SpectralBand excitation;
  SpectralBand emission;
  double brightness = 1.0;       // relative to fluorescein (extinction x quantum yield)
  double laser_line_nm = 0.0;    // the usual line, 0 when not given
  double emission_min_nm = 0.0;  // the usual emission band
  double emission_max_nm = 0.0;
};
std::ostream& operator<<(std::ostream& os, const Dye& dye);

class DyeLibrary {
 public:
  // config/dyes.yaml; every error is a ConfigError with file:line:column.
  static DyeLibrary load(const std::filesystem::path& path);
  static DyeLibrary from_config(const ConfigNode& root);

  // By name or alias, case-sensitive; nullptr when absent.
  const Dye* find(const std::string& name) const;
  const std::map<std::string, Dye>& dyes() const { return dyes_; }

 private:
  std::map<std::string, Dye> dyes_;
  std::map<std::string, std::string> alias_to_name_;
};

}  // namespace pinhole::drivers
