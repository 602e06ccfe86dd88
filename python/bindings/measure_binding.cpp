// pinhole.measure(array, voxel_um, ...): a whole stack in one call, the
// planes handed to the measurer where they lie in the array (no copy) when
// its layout allows, the GIL released while it measures.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include "array_planes.hpp"
#include "bindings.hpp"
#include "measure_arguments.hpp"
#include "pinhole/processing/streaming_measurer.hpp"
#include "psf_choice.hpp"
#include "result_binding.hpp"

namespace pinhole::python {
namespace {

std::vector<double> plane_positions(const py::object& z_um, int depth, double z_step_um) {
  std::vector<double> z(static_cast<std::size_t>(depth));
  if (z_um.is_none()) {
    for (int k = 0; k < depth; ++k) z[std::size_t(k)] = k * z_step_um;
    return z;
  }
  std::vector<double> given;
  try {
    given = z_um.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw py::value_error("z_um: expected a sequence of numbers, one per plane");
  }
  if (given.size() != z.size()) {
    throw py::value_error("z_um: " + std::to_string(given.size()) + " positions for " +
                          std::to_string(depth) + " planes");
  }
  return given;
}

Measurement measure(const py::array& array, const py::object& voxel_um, const py::object& iso,
                    const std::string& prefilter, const py::object& blur_sigma_um,
                    const py::object& gaussian_sigma_um, const std::string& vertices,
                    const std::string& ambiguity, double min_object_um3, double axial_scale,
                    int auto_iso_stride, int threads, const py::object& z_um, bool mesh) {
  const ArrayPlanes planes(array, 3, "array");
  MeasureArguments arguments =
      measure_arguments(iso, prefilter, blur_sigma_um, gaussian_sigma_um, vertices, ambiguity,
                        min_object_um3, axial_scale, auto_iso_stride, threads, mesh);
  const auto voxel = triple(voxel_um, "voxel_um", false);
  if (planes.depth() < 2) {
    throw py::value_error("array: a stack needs at least 2 planes to measure (has " +
                          std::to_string(planes.depth()) + ")");
  }
  const std::vector<double> z = plane_positions(z_um, planes.depth(), voxel[2]);
  const processing::Grid grid{planes.width(), planes.height(), planes.depth(), voxel[0], voxel[1]};

  // Planes the array cannot lend are packed once, up front, when the PSF
  // estimate reads them all; otherwise one at a time as they are pushed.
  const bool estimating = arguments.blur != BlurChoice::Given;
  std::vector<std::vector<std::uint8_t>> packed(estimating ? std::size_t(planes.depth()) : 1);
  std::vector<processing::SliceView> views;
  if (estimating) {
    for (int k = 0; k < planes.depth(); ++k)
      views.push_back(planes.plane(k, packed[std::size_t(k)]));
  }
  Measurement out;
  try {
    out.psf = choose_psf(arguments, grid, views, z);
    processing::MeasurementResult result;
    std::optional<processing::SurfaceMesh> surface;
    {
      py::gil_scoped_release release;
      processing::StreamingMeasurer measurer(grid, arguments.settings);
      // The array outlives the measurer, which is gone before this returns.
      const std::shared_ptr<const void> borrowed(array.data(), [](const void*) {});
      for (int k = 0; k < planes.depth(); ++k) {
        std::vector<std::uint8_t>& scratch = packed[estimating ? std::size_t(k) : 0];
        const processing::SliceView view =
            estimating ? views[std::size_t(k)] : planes.plane(k, scratch);
        if (planes.shared(k)) {
          measurer.push(k, z[std::size_t(k)], view, borrowed);
        } else {
          measurer.push(k, z[std::size_t(k)], view);
        }
      }
      result = measurer.result();
      if (mesh) surface = measurer.mesh();
    }
    out.settings = settings_dict(arguments.settings, result.iso);
    out.result = std::move(result);
    if (surface) out.mesh = py::cast(mesh_arrays(std::move(*surface)));
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("array: ") + e.what());
  }
  return out;
}

}  // namespace

void bind_measure(py::module_& module) {
  using namespace pybind11::literals;
  module.def(
      "measure", &measure, "array"_a, "voxel_um"_a, py::kw_only(), "iso"_a = "auto",
      "prefilter"_a = "gaussian-3d", "blur_sigma_um"_a = "auto", "gaussian_sigma_um"_a = py::none(),
      "vertices"_a = "exact", "ambiguity"_a = "asymptotic", "min_object_um3"_a = 0.0,
      "axial_scale"_a = 1.0, "auto_iso_stride"_a = 1, "threads"_a = 1, "z_um"_a = py::none(),
      "mesh"_a = false,
      R"doc(Measure every object of a z-stack: volume, area, centroid, bounding box, sphericity.

array: 3-D (z, y, x) uint8 or uint16 (other integer or floating types when every
    sample is a whole number in 0..65535: converted to uint16). Planes whose rows
    are x-contiguous are read in place, others are packed one at a time.
voxel_um: (x, y, z) in um; z is the plane spacing unless z_um gives each plane's z.
iso: 'auto' (the level estimated from the data) or a grey level.
prefilter: 'gaussian-3d' (default), 'median-3d', 'median-2d' or 'none'.
blur_sigma_um: the blur of the data (PSF) as Gaussian sigmas (x, y, z) in um,
    corrected in volume and area; 'auto' (default) reads it from the stack's own
    object boundaries and leaves no correction where they cannot tell it,
    'estimate' refuses such data, None or 'none' corrects nothing.
gaussian_sigma_um: the gaussian-3d prefilter's sigmas (x, y, z), default 0.25 each.
vertices: 'exact' or 'midpoint'; ambiguity: 'asymptotic', 'larger-volume', 'smaller-volume'.
min_object_um3: smaller objects are counted (small_objects), not listed.
axial_scale: multiplies z distances (refractive-index mismatch).
auto_iso_stride: the auto iso from every n-th plane.
threads: threads measuring in parallel (1..64; the numbers do not depend on it).
z_um: each plane's z in um (strictly increasing), e.g. Stack.z_um(c).
mesh: also return the surface as Measurement.mesh (pinhole.Mesh).

The same settings give the same numbers as `pinhole measure STACK.tif` to the
last bit. The GIL is released while the measurer runs; the array must not
change meanwhile. Raises ValueError for input the measurer refuses.)doc");
}

}  // namespace pinhole::python
