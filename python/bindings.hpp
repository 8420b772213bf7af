#pragma once
// The parts of qrl._qrl, one file each (qrl_module.cpp calls them in this order), and the
// keyword arguments several of them share.
#include <pybind11/pybind11.h>

#include <cstdint>
#include <optional>
#include <string>

#include "qrl/lattice_parameters.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::python {

namespace py = pybind11;

void bind_network(py::module_& m);       // network_bindings.cpp: Network, generator, files, exporters
void bind_stiffness(py::module_& m);     // stiffness_bindings.cpp: static_stiffness, analyze
void bind_cross_checks(py::module_& m);  // cross_check_bindings.cpp: dynamic, nonlinear
void bind_studies(py::module_& m);       // study_bindings.cpp: ensemble, sweep, calibrate
void bind_fracture(py::module_& m);      // fracture_bindings.cpp: fracture
void bind_memory(py::module_& m);        // memory_bindings.cpp: estimate_memory

// A seed 0 .. 2^64-1 (InvalidInput otherwise, not a TypeError).
std::uint64_t seed_from(const py::int_& seed);
// The lattice keywords of quasi_random_network (as qrl-stiffness's options), validated; lmin None
// (not given) is qrl::default_lmin, as for the tools.
QrlParameters lattice_from(int cells, double kdev, const py::int_& seed, double acut, double cphi0,
                           std::optional<double> lmin, double cL, double d);
// The solver keywords of static_stiffness, validated (StaticOptions::is_valid).
StaticOptions static_options_from(const std::string& solver, double cg_tol,
                                  const std::string& components, const std::string& cg_preconditioner,
                                  const std::string& ordering, int cg_max_iterations);

// The keyword lists, with the defaults of the C++ options, for the docstrings too.
#define QRL_PY_LATTICE_ARGS                                                                     \
  py::arg("cells") = QrlParameters{}.cells, py::arg("kdev") = QrlParameters{}.kdev,             \
  py::arg("seed") = QrlParameters{}.seed, py::arg("acut") = QrlParameters{}.a_cut,              \
  py::arg("cphi0") = QrlParameters{}.c_phi0, py::arg("lmin") = py::none(),                      \
  py::arg("cL") = QrlParameters{}.c_L, py::arg("d") = QrlParameters{}.d
#define QRL_PY_SOLVER_ARGS                                                                      \
  py::arg("solver") = "auto", py::arg("cg_tol") = 1e-6, py::arg("components") = "all",          \
  py::arg("cg_preconditioner") = "two-level", py::arg("ordering") = "metis",                    \
  py::arg("cg_max_iterations") = 20000

// The docstring lines of those keywords (the lattice's ranges and defaults from qrl::allowed and
// QrlParameters).
extern const std::string kLatticeArgsDoc;
extern const char* const kSolverArgsDoc;

}  // namespace qrl::python
