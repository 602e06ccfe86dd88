// The extension module pinhole._pinhole; python/pinhole/__init__.py exports it as `pinhole`.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "pinhole/processing/heap_policy.hpp"

PYBIND11_MODULE(_pinhole, module) {
  module.doc() = "pinhole's marching-cubes measurer and stack reader on NumPy arrays";
  module.attr("__version__") = PINHOLE_VERSION;
  pinhole::python::bind_results(module);
  pinhole::python::bind_measure(module);
  pinhole::python::bind_streaming(module);
  pinhole::python::bind_stack(module);
  // A process-wide choice, so the program makes it, not the import.
  module.def("keep_freed_heap_for_reuse", &pinhole::processing::keep_freed_heap_for_reuse,
             "Keep freed memory in the heap for the next measurement instead of handing it back\n"
             "to the kernel (as the pinhole CLI and pinholed do at start-up): later measurements\n"
             "then reuse warm pages. Process-wide; call it once, before starting threads.");
}
