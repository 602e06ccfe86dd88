// The extension module pinhole._pinhole; python/pinhole/__init__.py exports it as `pinhole`.
#include <pybind11/pybind11.h>

#include "bindings.hpp"

PYBIND11_MODULE(_pinhole, module) {
  module.doc() = "pinhole's marching-cubes measurer and stack reader on NumPy arrays";
  module.attr("__version__") = PINHOLE_VERSION;
  pinhole::python::bind_results(module);
  pinhole::python::bind_measure(module);
  pinhole::python::bind_streaming(module);
  pinhole::python::bind_stack(module);
}
