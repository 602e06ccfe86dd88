#pragma once
// `pinhole measure STACK --method ellipse-fit`: the report's ellipse-fit
// cumulative space (processing/ellipse_fit_measurer.hpp) on a saved stack,
// reported like the marching cubes' result.

#include <CLI/CLI.hpp>
#include <array>
#include <string>

#include "filtered_planes.hpp"
#include "measure_args.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"

namespace pinhole::cli {

// --combine, --spline, --supersample.
void add_ellipse_fit_options(CLI::App& cmd, EllipseFitOptions& options);

// Throws BadInput when the method's own options are given without it, or,
// with it, options that only the marching cubes take.
void check_ellipse_fit_options(const MeasureArgs& args);

// What measure_command.cpp has resolved from the file and the options.
struct EllipseFitInput {
  const acquisition::StackInfo& info;
  const FilteredPlanes& planes;
  int channel = 0;
  std::array<double, 3> voxel_um{};
  std::string iso;  // --iso as given: must be one number
  double min_object_um3 = 0;
};

MeasuredStack measure_ellipse_fit(const EllipseFitInput& input, const EllipseFitOptions& options);

}  // namespace pinhole::cli
