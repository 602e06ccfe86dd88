#include "measure_method.hpp"

#include <fmt/format.h>

namespace pinhole::acquisition {

namespace {

using drivers::ConfigNode;

int read_min_cube(const ConfigNode& node) {
  const ConfigNode v = node.child("min_cube");
  const std::string text = v.as_string();
  double fraction = 0;
  if (const std::size_t slash = text.find('/');
      slash != std::string::npos && text.substr(0, slash) == "1") {
    try {
      std::size_t used = 0;
      const double den = std::stod(text.substr(slash + 1), &used);
      if (used == text.size() - slash - 1 && den > 0) fraction = 1 / den;
    } catch (const std::exception&) {
    }
  } else {
    try {
      fraction = v.as_number();
    } catch (const drivers::ConfigError&) {
    }
  }
  const std::optional<int> levels = processing::levels_for_min_cube(fraction);
  if (!levels) {
    v.fail(fmt::format(
        "must be 1, 1/2, 1/4, ... 1/64 of a voxel edge (or 0.5, 0.25, ... 0.015625) (got '{}')",
        text));
  }
  return *levels;
}

}  // namespace

std::optional<processing::DividingCubesSettings> read_measure_method(
    const ConfigNode& node, processing::MeasureSettings& settings, bool blur_from_psf) {
  const bool dividing = node.choice_or("method", {"marching-cubes", "dividing-cubes"},
                                       "marching-cubes") == "dividing-cubes";
  if (!dividing) {
    for (const char* key : {"min_cube", "levels"}) {
      if (node.has(key)) node.child(key).fail("applies to method: dividing-cubes only");
    }
    return std::nullopt;
  }
  auto refuse = [&](const char* key, const char* reason) {
    node.child(key).fail(fmt::format("does not apply to method: dividing-cubes ({})", reason));
  };
  if (node.has("vertices")) refuse("vertices", "it places no surface vertices");
  if (node.has("ambiguity")) refuse("ambiguity", "its cubes have no ambiguous faces");
  if (node.has("prefilter") && settings.prefilter != processing::Prefilter::None) {
    refuse("prefilter", "it measures the raw samples: give none or leave it out");
  }
  if (node.has("gaussian_sigma_um")) refuse("gaussian_sigma_um", "it measures the raw samples");
  if (blur_from_psf || settings.blur_sigma_um)
    refuse("blur_correction", "the correction needs marching cubes' surface");
  if (settings.keep_mesh) refuse("mesh", "it makes no surface mesh");
  if (settings.threads != 1) refuse("threads", "it measures on one thread");
  if (!settings.iso) {
    const ConfigNode at = node.has("iso") ? node.child("iso") : node.child("method");
    at.fail(
        "dividing-cubes in a live scan needs a numeric iso: it measures each slab as it comes, and "
        "an auto "
        "level waits for the whole stack (measure the saved stack with pinhole measure --method "
        "dividing-cubes for an auto level)");
  }
  if (node.has("min_cube") && node.has("levels"))
    node.child("levels").fail("give min_cube or levels, not both");
  processing::DividingCubesSettings d;
  d.iso = *settings.iso;
  d.levels =
      node.has("min_cube")
          ? read_min_cube(node)
          : int(node.has("levels") ? node.integer_in("levels", 0, processing::kMaxDividingLevels)
                                   : d.levels);
  d.min_object_um3 = settings.min_object_um3;
  d.axial_scale = settings.axial_scale;
  settings.prefilter = processing::Prefilter::None;
  return d;
}

}  // namespace pinhole::acquisition
