// qrl._qrl: the Python bindings of qrl's public API (include/qrl), wrapped by the package
// python/qrl. Everything crosses as numpy arrays, copied once in C++ (no Python loop per spring);
// arrays.hpp says how they are checked. One file per part (bindings.hpp).
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "qrl/error.hpp"
#include "qrl/version.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_qrl, m) {
  m.doc() = "qrl: effective elastic stiffness of quasi-random lattices and periodic spring networks "
            "(C++ bindings; see the package qrl).";
  m.attr("__version__") = qrl::kVersion;

  // Errors: qrl.Error (a RuntimeError) is the base of UnstableLattice and SolverFailure;
  // InvalidInput is a ValueError (what Python code expects for a bad argument). Ctrl-C arrives
  // as Python's own KeyboardInterrupt (interrupt.hpp), never as qrl::Interrupted. Registered base
  // first: pybind11 tries the latest translator first, so the derived classes win.
  static py::exception<qrl::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<qrl::InvalidInput> invalid(m, "InvalidInput", PyExc_ValueError);
  static py::exception<qrl::UnstableLattice> unstable(m, "UnstableLattice", error.ptr());
  static py::exception<qrl::SolverFailure> failure(m, "SolverFailure", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const qrl::InvalidInput& e) {
      invalid(e.what());
    } catch (const qrl::UnstableLattice& e) {
      unstable(e.what());
    } catch (const qrl::SolverFailure& e) {
      failure(e.what());
    } catch (const qrl::Error& e) {
      error(e.what());
    }
  });


  qrl::python::bind_network(m);
  qrl::python::bind_stiffness(m);
  qrl::python::bind_cross_checks(m);
  qrl::python::bind_studies(m);
  qrl::python::bind_fracture(m);
  qrl::python::bind_memory(m);
}
