// liftoff._core: the pybind11 module. The bindings convert arguments, release the GIL around
// the C++ core, and convert the results back; plots, CLI and file formats live in Python.
#include "bindings.hpp"
#include "liftoff/error.hpp"

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  m.doc() = "C++ core of liftoff: hybrid dynamics of a simple jumping robot";
  m.attr("__version__") = LIFTOFF_VERSION;
  // liftoff.InvalidArgument is a ValueError, so callers may catch either.
  py::register_exception<liftoff::InvalidArgument>(m, "InvalidArgument", PyExc_ValueError);
  py::register_exception<liftoff::SolverError>(m, "SolverError", PyExc_RuntimeError);
  liftoff::python::bind_substrate(m);  // first: Robot and simulate take a Substrate
  liftoff::python::bind_core(m);
  liftoff::python::bind_sweep(m);
  liftoff::python::bind_waveform(m);
  liftoff::python::bind_limits(m);
}
