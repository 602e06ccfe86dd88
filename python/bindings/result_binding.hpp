#pragma once
// What the module returns: pinhole.Object (one measured object), pinhole.Mesh
// (the measured surface as NumPy arrays) and pinhole.Measurement (the objects
// with the settings they were measured with).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/surface_mesh.hpp"

namespace pinhole::python {

namespace py = pybind11;

struct Mesh {
  py::array vertices;    // (n, 3) float32: x, y, z in um
  py::array faces;       // (m, 3) uint32: vertex indices, counter-clockwise seen from outside
  py::array object_ids;  // (m,) int32: each face's Object.id, 0 for objects not listed
};

struct Measurement {
  processing::MeasurementResult result;
  py::dict settings;  // as pinhole measure --json's report.settings
  py::dict psf;       // where blur_sigma_um came from (report.settings.psf)
  py::object mesh = py::none();
};

// The arrays own the mesh's memory (moved, not copied). Needs the GIL.
Mesh mesh_arrays(processing::SurfaceMesh&& mesh);

}  // namespace pinhole::python
