// pinhole.StreamingMeasurer: slices pushed one at a time as an acquisition
// delivers them, in any order, with live results between pushes. Every call
// that measures releases the GIL; calls on one measurer from several Python
// threads take turns.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "array_planes.hpp"
#include "bindings.hpp"
#include "measure_arguments.hpp"
#include "pinhole/processing/streaming_measurer.hpp"
#include "result_binding.hpp"

namespace pinhole::python {
namespace {

class PyStreamingMeasurer {
 public:
  PyStreamingMeasurer(const py::object& shape, const py::object& pixel_um,
                      const MeasureArguments& arguments)
      : settings_(arguments.settings) {
    std::vector<int> dims;
    try {
      dims = shape.cast<std::vector<int>>();
    } catch (const py::cast_error&) {
    }
    if (dims.size() != 3) throw py::value_error("shape: expected (depth, height, width)");
    std::array<double, 2> pixel{};
    bool pixel_ok = false;
    try {
      const auto p = pixel_um.cast<std::vector<double>>();
      pixel_ok = p.size() == 2;
      if (pixel_ok) pixel = {p[0], p[1]};
    } catch (const py::cast_error&) {
    }
    if (!pixel_ok) throw py::value_error("pixel_um: expected two positive numbers (x, y) in um");
    const processing::Grid grid{dims[2], dims[1], dims[0], pixel[0], pixel[1]};
    try {
      measurer_ = std::make_unique<processing::StreamingMeasurer>(grid, settings_);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
  }

  void push(int z_index, double z_um, const py::array& slice) {
    const ArrayPlanes plane(slice, 2, "slice");
    std::vector<std::uint8_t> scratch;
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    try {
      measurer_->push(z_index, z_um, plane.plane(0, scratch));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("slice " + std::to_string(z_index) + ": " + e.what());
    }
  }

  bool complete() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return measurer_->complete();
  }

  Measurement snapshot() {
    return wrap(measure_locked([&] { return measurer_->snapshot(); }));
  }
  Measurement measured_so_far() {
    return wrap(measure_locked([&] { return measurer_->measured_so_far(); }));
  }
  Measurement result() {
    return wrap(measure_locked([&] {
      if (!measurer_->complete())
        throw std::logic_error("result(): slices are still missing (complete() is False)");
      return measurer_->result();
    }));
  }

  Mesh mesh() {
    processing::SurfaceMesh surface;
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!measurer_->complete())
        throw std::logic_error("mesh(): slices are still missing (complete() is False)");
      if (!settings_.keep_mesh)
        throw std::logic_error("mesh(): the measurer was made without mesh=True");
      surface = measurer_->mesh();
    }
    return mesh_arrays(std::move(surface));
  }

 private:
  template <typename F>
  processing::MeasurementResult measure_locked(F&& f) {
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    return f();
  }
  Measurement wrap(processing::MeasurementResult&& r) {
    Measurement m;
    m.settings = settings_dict(settings_, r.iso);
    m.psf["source"] = "argument";
    m.result = std::move(r);
    return m;
  }

  processing::MeasureSettings settings_;
  mutable std::mutex mutex_;
  std::unique_ptr<processing::StreamingMeasurer> measurer_;
};

}  // namespace

void bind_streaming(py::module_& module) {
  using namespace pybind11::literals;
  py::class_<PyStreamingMeasurer>(module, "StreamingMeasurer",
                                  R"doc(Measures a z-stack while its slices arrive.

shape: (depth, height, width) of the final stack; pixel_um: (x, y) in um. The
keyword settings are pinhole.measure()'s, except that the blur cannot be read
from a stack not yet seen: blur_sigma_um is (x, y, z), None or 'none'.
A slab (two z-adjacent slices) is measured as soon as both are present,
whatever the arrival order; the numbers are the same bits for every order.)doc")
      .def(py::init([](const py::object& shape, const py::object& pixel_um, const py::object& iso,
                       const std::string& prefilter, const py::object& blur_sigma_um,
                       const py::object& gaussian_sigma_um, const std::string& vertices,
                       const std::string& ambiguity, double min_object_um3, double axial_scale,
                       int auto_iso_stride, int threads, bool mesh) {
             MeasureArguments a = measure_arguments(
                 iso, prefilter, blur_sigma_um, gaussian_sigma_um, vertices, ambiguity,
                 min_object_um3, axial_scale, auto_iso_stride, threads, mesh);
             if (a.blur != BlurChoice::Given) {
               throw py::value_error(
                   "blur_sigma_um: 'auto' and 'estimate' read the whole stack; the streaming "
                   "measurer "
                   "takes (x, y, z), None or 'none' (pinhole.measure() estimates it)");
             }
             return std::make_unique<PyStreamingMeasurer>(shape, pixel_um, a);
           }),
           "shape"_a, "pixel_um"_a, py::kw_only(), "iso"_a = "auto", "prefilter"_a = "gaussian-3d",
           "blur_sigma_um"_a = py::none(), "gaussian_sigma_um"_a = py::none(),
           "vertices"_a = "exact", "ambiguity"_a = "asymptotic", "min_object_um3"_a = 0.0,
           "axial_scale"_a = 1.0, "auto_iso_stride"_a = 1, "threads"_a = 1, "mesh"_a = false)
      .def("push", &PyStreamingMeasurer::push, "z_index"_a, "z_um"_a, "slice"_a,
           "Add slice z_index (0..depth-1) at z_um (stage read-back, strictly increasing with the\n"
           "index): a 2-D (height, width) array, copied. Releases the GIL while it measures.")
      .def("complete", &PyStreamingMeasurer::complete,
           "Whether every slice has been pushed and measured.")
      .def("snapshot", &PyStreamingMeasurer::snapshot,
           "What is measured so far, work in flight (threads > 1) finished first.")
      .def("measured_so_far", &PyStreamingMeasurer::measured_so_far,
           "What is measured so far, as committed; changes nothing however often it is called.")
      .def("result", &PyStreamingMeasurer::result,
           "The final measurement (RuntimeError until complete()).")
      .def("mesh", &PyStreamingMeasurer::mesh,
           "The final surface (needs mesh=True and complete()).");
}

}  // namespace pinhole::python
