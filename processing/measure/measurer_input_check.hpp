#pragma once

// What the measurer refuses before it starts: an unusable grid or settings.

#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::processing::mc {

// settings, unless the grid or they are unusable: then std::invalid_argument
// (bad_input.hpp) saying which value and why.
const MeasureSettings& checked_measurer_input(const Grid& grid, const MeasureSettings& settings);

}  // namespace pinhole::processing::mc
