// The parts of handsim's Python module (module.cpp), one function per submodule.
#pragma once

#include <pybind11/pybind11.h>

namespace handsim::python {

void bind_gfo(pybind11::module_& m);  // handsim.gfo (gfo_bindings.cpp)
void bind_run(pybind11::module_& m);  // scenarios and runs (run_bindings.cpp)

}  // namespace handsim::python
