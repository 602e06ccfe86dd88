#pragma once
// blur_sigma_um="auto" / "estimate": the blur read from the stack's own object
// boundaries (processing::estimate_psf), as `pinhole measure` reads it from a
// stack whose metadata does not give it.

#include <pybind11/pybind11.h>

#include <span>
#include <vector>

#include "measure_arguments.hpp"
#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/psf_estimate.hpp"
#include "pinhole/processing/slice.hpp"

namespace pinhole::python {

// Sets arguments.settings.blur_sigma_um from the estimate and returns the
// Measurement.psf record. Estimate: ValueError when the data cannot tell it.
// Given: only the record. Runs the estimate without the GIL.
py::dict choose_psf(MeasureArguments& arguments, const processing::Grid& grid,
                    std::span<const processing::SliceView> slices, std::span<const double> z_um);

}  // namespace pinhole::python
