// handsim._core: the compiled part of the Python package (src/python/handsim/ is the rest).
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "handsim/version.h"

PYBIND11_MODULE(_core, m) {
  m.doc() = "handsim's solvers and simulator (use the handsim package, not this module)";
  m.attr("__version__") = HANDSIM_VERSION;
  pybind11::module_ gfo = m.def_submodule("gfo", "grasp-force solvers on numpy arrays");
  handsim::python::bind_gfo(gfo);
  handsim::python::bind_run(m);
}
