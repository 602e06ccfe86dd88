#pragma once
// The parts of the module, each adding its functions and classes
// (module.cpp calls them in order: results first, as the others return them).

#include <pybind11/pybind11.h>

namespace pinhole::python {

namespace py = pybind11;

void bind_results(py::module_& module);    // result_binding.cpp
void bind_measure(py::module_& module);    // measure_binding.cpp
void bind_streaming(py::module_& module);  // streaming_binding.cpp
void bind_stack(py::module_& module);      // stack_binding.cpp

}  // namespace pinhole::python
