// estimate_memory: what a stiffness computation will need in memory (qrl/memory.hpp), for a
// network in hand (CHOLMOD's analysis of its Hessian where it would be factorised) or for lattice
// parameters before any lattice is generated.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "qrl/memory.hpp"
#include "qrl/network.hpp"

namespace qrl::python {

namespace {

MemoryOptions memory_options_from(const std::string& method, const std::string& solver, int realizations,
                                  int threads) {
  MemoryOptions o;
  o.fracture = method == "fracture";
  if (!o.fracture)
    o.method = option_from<StiffnessMethod>(method, "method", "'static', 'dynamic', 'nonlinear', 'fracture'");
  o.solver.solver = option_from<LinearSolver>(solver, "solver", "'auto', 'cholmod', 'cg'");
  o.realizations = realizations;
  o.threads = threads;
  return o;
}

const char* const kMemoryDoc = R"doc(
method        'static' (default), 'dynamic' or 'nonlinear', as qrl-stiffness --method, or
              'fracture' (qrl.fracture: its factor, kept and modified, and each spring's response)
solver        the static route's solver: 'auto' (default), 'cholmod' or 'cg'
threads       threads in all (0: all cores); default 1

Returns a MemoryEstimate (bytes). Fitted to fresh peaks of qrl-stiffness and qrl-fracture, every
one within -16 % ... +18 % (data/memory_peaks.csv), promised within +-25 % at N = 4 ... 80. Raises qrl.InvalidInput for
invalid arguments.
)doc";

}  // namespace

void bind_memory(py::module_& m) {
  py::class_<MemoryEstimate>(m, "MemoryEstimate", "What a computation will need in memory (qrl/memory.hpp).")
      .def_readonly("resident_bytes", &MemoryEstimate::resident_bytes, "peak resident memory of the process, bytes")
      .def_readonly("address_space_bytes", &MemoryEstimate::address_space_bytes,
                    "what it maps in all (for ulimit -v), bytes")
      .def_readonly("factor_bytes", &MemoryEstimate::factor_bytes,
                    "of resident_bytes: one realization's Cholesky factor of H with CHOLMOD's workspace (0: none)")
      .def_readonly("cholmod", &MemoryEstimate::cholmod, "the Hessian is factorised")
      .def_readonly("factor_analysed", &MemoryEstimate::factor_analysed,
                    "factor_bytes from CHOLMOD's analysis of this network's Hessian (else the fitted law)")
      .def_readonly("route", &MemoryEstimate::route, "e.g. 'static, CHOLMOD'")
      .def("__repr__", [](const MemoryEstimate& e) {
        return "MemoryEstimate(" + e.route + ", resident " + std::to_string(e.resident_bytes / 1e6) + " MB)";
      });

  m.def(
      "estimate_memory",
      [](const Network& network, const std::string& method, const std::string& solver, int threads) {
        const MemoryOptions o = memory_options_from(method, solver, 1, threads);
        py::gil_scoped_release release;
        return estimate_memory(network, o);
      },
      py::arg("network"), py::arg("method") = "static", py::arg("solver") = "auto",
      py::arg("threads") = MemoryOptions{}.threads,
      (std::string(R"doc(
The memory a stiffness computation of `network` will need, one realization. Where the route
factorises the Hessian, its factor's size is CHOLMOD's symbolic analysis of this network.
)doc") + kMemoryDoc).c_str());

  m.def(
      "estimate_memory",
      [](int cells, double kdev, const py::int_& seed, double acut, double cphi0, std::optional<double> lmin,
         double cL, double d, const std::string& method, const std::string& solver, int realizations,
         int threads) {
        const QrlParameters p = lattice_from(cells, kdev, seed, acut, cphi0, lmin, cL, d);
        return estimate_memory(p, memory_options_from(method, solver, realizations, threads));
      },
      QRL_PY_LATTICE_ARGS, py::arg("method") = "static", py::arg("solver") = "auto",
      py::arg("realizations") = MemoryOptions{}.realizations, py::arg("threads") = MemoryOptions{}.threads,
      (std::string(R"doc(
The memory a stiffness computation of a quasi-random lattice will need, before it is generated
(its factor's size from a law fitted to CHOLMOD's analyses). As qrl-stiffness with these
options: realizations (>= 1; default 1) are solved min(realizations, threads) at once.
)doc") + kMemoryDoc + kLatticeArgsDoc).c_str());
}

}  // namespace qrl::python
