#include "psf_choice.hpp"

namespace pinhole::python {
namespace {

py::dict estimate_dict(const processing::PsfEstimate& e) {
  py::dict d;
  d["source"] = "estimated";
  d["estimable"] = true;
  d["sigma_xy_um"] = e.sigma_xy_um;
  d["sigma_z_um"] = e.sigma_z_um;
  d["sigma_xy_se_um"] = e.sigma_xy_se_um;
  d["sigma_z_se_um"] = e.sigma_z_se_um;
  const auto b = e.blur_sigma_um();
  d["blur_sigma_um"] = py::make_tuple(b[0], b[1], b[2]);
  d["lateral_profiles"] = e.lateral_profiles;
  d["axial_profiles"] = e.axial_profiles;
  d["background"] = e.background;
  d["contrast"] = e.contrast;
  d["note"] = e.note.empty() ? py::object(py::none()) : py::object(py::str(e.note));
  return d;
}

}  // namespace

py::dict choose_psf(MeasureArguments& arguments, const processing::Grid& grid,
                    std::span<const processing::SliceView> slices, std::span<const double> z_um) {
  py::dict psf;
  if (arguments.blur == BlurChoice::Given) {
    psf["source"] = "argument";
    return psf;
  }
  processing::PsfEstimate estimate;
  {
    py::gil_scoped_release release;
    estimate = processing::estimate_psf(grid, slices, z_um);
  }
  if (estimate.estimable) {
    arguments.settings.blur_sigma_um = estimate.blur_sigma_um();
    return estimate_dict(estimate);
  }
  if (arguments.blur == BlurChoice::Estimate) {
    throw py::value_error("array: the PSF cannot be estimated from the data: " + estimate.reason +
                          "; pass blur_sigma_um=(x, y, z)");
  }
  psf["source"] = "none";
  psf["reason"] = "not estimable from the data: " + estimate.reason;
  return psf;
}

}  // namespace pinhole::python
