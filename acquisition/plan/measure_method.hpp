#pragma once
// A plan's `measure: {method: ...}`: marching cubes (the default) or dividing
// cubes, whose settings are checked against the rest of the section.

#include <optional>

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/processing/dividing_cubes.hpp"
#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::acquisition {

// The dividing-cubes settings when the section asks for that method (and
// settings.prefilter set to none), else empty. Throws drivers::ConfigError at
// the key that does not fit: a marching-cubes-only key, an auto iso (a live
// scan measures each slab as it comes, so the level must be known), a
// smallest cube that is not 1/2^L of a voxel edge, or min_cube / levels with
// marching cubes.
std::optional<processing::DividingCubesSettings> read_measure_method(
    const drivers::ConfigNode& node, processing::MeasureSettings& settings, bool blur_from_psf);

}  // namespace pinhole::acquisition
