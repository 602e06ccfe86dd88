#pragma once
// The keyword arguments of pinhole.measure() and pinhole.StreamingMeasurer
// as the measurer's settings, checked as `pinhole measure` checks its
// options: the same names of modes, the same ranges, the same messages with
// the keyword in place of the flag.

#include <pybind11/pybind11.h>

#include <array>
#include <optional>
#include <string>

#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::python {

namespace py = pybind11;

// How the blur of the data (the PSF) is chosen.
enum class BlurChoice {
  Given,     // a tuple, or None / "none" (no correction)
  Auto,      // read from the stack's own boundaries; none where they cannot tell it
  Estimate,  // read from them, refused where they cannot tell it
};

struct MeasureArguments {
  processing::MeasureSettings settings;
  BlurChoice blur = BlurChoice::Given;
};

// iso: "auto" or a number; prefilter, vertices, ambiguity: the CLI's names;
// blur_sigma_um: (x, y, z), None, "none", "auto" or "estimate";
// gaussian_sigma_um: (x, y, z) or None for the default.
MeasureArguments measure_arguments(const py::object& iso, const std::string& prefilter,
                                   const py::object& blur_sigma_um,
                                   const py::object& gaussian_sigma_um, const std::string& vertices,
                                   const std::string& ambiguity, double min_object_um3,
                                   double axial_scale, int auto_iso_stride, int threads,
                                   bool keep_mesh);

// (x, y, z) of positive (allow_zero: non-negative) finite numbers; `keyword`
// names the argument in the message.
std::array<double, 3> triple(const py::object& value, const std::string& keyword, bool allow_zero);

// The settings as pinhole measure --json reports them (report.settings).
py::dict settings_dict(const processing::MeasureSettings& settings, double iso_used);

}  // namespace pinhole::python
