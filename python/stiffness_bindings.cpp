// static_stiffness and what it returns, and analyze: the exact relaxed C and its moduli.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "interrupt.hpp"
#include "qrl/elasticity.hpp"
#include "qrl/network.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::python {

StaticOptions static_options_from(const std::string& solver, double cg_tol,
                                  const std::string& components, const std::string& cg_preconditioner,
                                  const std::string& ordering, int cg_max_iterations) {
  StaticOptions options;
  options.solver = option_from<LinearSolver>(solver, "solver", "'auto', 'cholmod', 'cg'");
  options.components = option_from<Components>(components, "components", "'all', 'cubic'");
  options.cg_preconditioner = option_from<CgPreconditioner>(
      cg_preconditioner, "cg_preconditioner", "'two-level', 'block-jacobi', 'jacobi'");
  options.ordering = option_from<Ordering>(ordering, "ordering", "'metis', 'amd'");
  options.cg_tolerance = cg_tol;
  options.cg_max_iterations = cg_max_iterations;
  std::string why;
  if (!options.is_valid(&why)) throw InvalidInput(why);
  return options;
}

const char* const kSolverArgsDoc = R"doc(solver             'auto' (default; CG except small systems, CHOLMOD where stability needs proof),
                   'cholmod' (sparse Cholesky, the reference) or 'cg'
cg_tol             CG relative residual tolerance in (0, 1); the promised relative error of C is
                   100*cg_tol^2; default 1e-6
components         'all' (default, the full 6x6) or 'cubic' (C_11, C_66 and C_21 + C_31 only)
cg_preconditioner  'two-level' (default), 'block-jacobi', 'jacobi'
ordering           CHOLMOD's fill-reducing ordering: 'metis' (default) or 'amd'
cg_max_iterations  >= 1; default 20000
)doc";

namespace {

void bind_result_types(py::module_& m) {
  py::class_<StiffnessDiagnostics>(m, "StiffnessDiagnostics",
                                        "How C was obtained and how accurate it is (see qrl/stiffness.hpp).")
      .def_readonly("relaxed", &StiffnessDiagnostics::relaxed, "False when C is the Born term (no relaxation)")
      .def_readonly("solver", &StiffnessDiagnostics::solver, "'cholmod', 'cg' or 'none'")
      .def_property_readonly(
          "stability", [](const StiffnessDiagnostics& d) { return std::string(to_string(d.stability)); },
                    "'cholesky' (proven), 'construction' or 'cg-curvature' (necessary condition only)")
      .def_readonly("residual", &StiffnessDiagnostics::residual, "||HU - Xi||_F / ||Xi||_F")
      .def_readonly("rcond", &StiffnessDiagnostics::rcond, "CHOLMOD's reciprocal condition estimate (NaN for CG)")
      .def_readonly("min_eigenvalue_C", &StiffnessDiagnostics::min_eigenvalue_C, "units of C; NaN if C incomplete")
      .def_readonly("asymmetry", &StiffnessDiagnostics::asymmetry, "max|C - C^T| before symmetrization")
      .def_readonly("iterations", &StiffnessDiagnostics::iterations, "CG iterations, all right-hand sides")
      .def_readonly("hessian_nonzeros", &StiffnessDiagnostics::hessian_nonzeros)
      .def_readonly("factor_nonzeros", &StiffnessDiagnostics::factor_nonzeros)
      .def_readonly("factor_flops", &StiffnessDiagnostics::factor_flops)
      .def_readonly("xi_norm", &StiffnessDiagnostics::xi_norm, "||Xi||_F")
      .def_readonly("error_estimate", &StiffnessDiagnostics::error_estimate,
                    "estimated max|dC_ij| / max|C_ij| (solver_error + rounding_error); an estimate, "
                    "not a bound (CG's lambda_min is a Ritz value, an upper estimate of it)")
      .def_readonly("solver_error", &StiffnessDiagnostics::solver_error,
                    "estimated relative error of C from the linear solve (CHOLMOD: refinement's r^T H^-1 r; "
                    "CG: r^T M^-1 r over Lanczos's smallest Ritz value, an upper estimate of lambda_min)")
      .def_readonly("rounding_error", &StiffnessDiagnostics::rounding_error,
                    "estimated relative round-off of the spring sum")
      .def_readonly("fallback", &StiffnessDiagnostics::fallback, "why 'auto' left CG for CHOLMOD ('' if not)");

  py::class_<StiffnessTimings>(m, "StiffnessTimings", "Wall-clock times of a solve, in seconds.")
      .def_readonly("assemble", &StiffnessTimings::assemble)
      .def_readonly("analyse", &StiffnessTimings::analyse)
      .def_readonly("factorize", &StiffnessTimings::factorize)
      .def_readonly("solve", &StiffnessTimings::solve)
      .def_readonly("born", &StiffnessTimings::born)
      .def_readonly("total", &StiffnessTimings::total);

  py::class_<PaperConstants>(m, "PaperConstants",
                                  "The paper's C11 = C_11, C12 = (C_21 + C_31)/2, C44 = C_66 (units of C).")
      .def_readonly("C11", &PaperConstants::C11)
      .def_readonly("C12", &PaperConstants::C12)
      .def_readonly("C44", &PaperConstants::C44);

  py::class_<StiffnessResult>(m, "StiffnessResult", "The result of static_stiffness.")
      .def_property_readonly("C", [](const StiffnessResult& r) { return matrix6_array(r.C); },
                             "(6, 6) float64: C in Voigt order 11 22 33 23 13 12, engineering shear, "
                             "energy per volume in the network's units; NaN where not measured")
      .def_readonly("complete", &StiffnessResult::complete, "every entry of C measured")
      .def_readonly("paper", &StiffnessResult::paper)
      .def_readonly("diagnostics", &StiffnessResult::diagnostics)
      .def_readonly("timings", &StiffnessResult::timings)
      .def("brief_report", [](const StiffnessResult& r) { return brief_report(r); },
           "One line: the paper's constants, the error estimate, the solver and stability, the time");

}

void bind_static_stiffness(py::module_& m) {
  m.def(
      "static_stiffness",
      [](const Network& network, const std::string& solver, double cg_tol, const std::string& components,
         const std::string& cg_preconditioner, const std::string& ordering, int cg_max_iterations) {
        StaticOptions options = static_options_from(solver, cg_tol, components, cg_preconditioner,
                                                    ordering, cg_max_iterations);
        return interruptible([&](const InterruptCheck& check) {  // the network is immutable
          options.interrupt = check;
          return static_stiffness(network, options);
        });
      },
      py::arg("network"), QRL_PY_SOLVER_ARGS,
      (std::string(R"doc(
The relaxed elastic stiffness C of a network at its stress-free reference state (exact linear
response), as `qrl-stiffness --method static`. Releases the GIL while it solves; Ctrl-C stops it
(KeyboardInterrupt) between CG iterations, or before the factorisation, which runs to its end.

)doc") + kSolverArgsDoc + R"doc(
Returns a StiffnessResult: C (6x6 numpy, units energy/volume of the network), paper, diagnostics,
timings. Raises qrl.InvalidInput (bad options, a network not at rest), qrl.UnstableLattice
(floppy or unstable), qrl.SolverFailure (accuracy not reached).
)doc").c_str());

  // For tools/bench_python.py: the library call alone, timed in C++ (no argument conversion, no
  // result conversion), beside which the benchmark times qrl.static_stiffness from Python.
  m.def(
      "_library_call_seconds",
      [](const Network& network, const std::string& solver, double cg_tol) {
        const StaticOptions options = static_options_from(solver, cg_tol, "all", "two-level", "metis", 20000);
        py::gil_scoped_release release;
        const auto start = std::chrono::steady_clock::now();
        const StiffnessResult result = static_stiffness(network, options);
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      },
      py::arg("network"), py::arg("solver") = "auto", py::arg("cg_tol") = 1e-6,
      "Seconds of one qrl::static_stiffness call made from C++ (the overhead benchmark's baseline).");

}

void bind_moduli(py::module_& m) {
  py::class_<Moduli>(m, "Moduli", R"doc(
Moduli of a C (units of C; eta, nu, nu_H, A_U dimensionless): the cubic averages C11, C12, C44
with eta, E, nu, and the Voigt/Reuss/Hill averages K_*, G_*, E_H, nu_H and A_U (NaN where C is
incomplete).
)doc")
      .def_readonly("C11", &Moduli::C11)
      .def_readonly("C12", &Moduli::C12)
      .def_readonly("C44", &Moduli::C44)
      .def_readonly("eta", &Moduli::eta)
      .def_readonly("E", &Moduli::E)
      .def_readonly("nu", &Moduli::nu)
      .def_readonly("K_V", &Moduli::K_V)
      .def_readonly("G_V", &Moduli::G_V)
      .def_readonly("K_R", &Moduli::K_R)
      .def_readonly("G_R", &Moduli::G_R)
      .def_readonly("K_H", &Moduli::K_H)
      .def_readonly("G_H", &Moduli::G_H)
      .def_readonly("E_H", &Moduli::E_H)
      .def_readonly("nu_H", &Moduli::nu_H)
      .def_readonly("A_U", &Moduli::A_U)
      .def("as_dict", [](const Moduli& moduli) {
        py::dict d;
        for (const auto& v : named_values(moduli)) d[v.name] = v.value;
        return d;
      }, "The moduli by name, in the order of the tools' tables and JSON.");

  m.def("analyze", [](const StiffnessResult& r) { return analyze(r); }, py::arg("result"),
        "Moduli of a StiffnessResult (the paper's constants alone when C is incomplete).");
  m.def("analyze", [](const py::object& C) { return analyze(matrix6_from(C)); }, py::arg("C"),
        "Moduli of a 6x6 C (Voigt order, engineering shear). qrl.UnstableLattice unless C is "
        "positive definite; qrl.InvalidInput for a wrong shape, dtype or a non-finite entry.");
}

}  // namespace

void bind_stiffness(py::module_& m) {
  bind_result_types(m);
  bind_static_stiffness(m);
  bind_moduli(m);
}

}  // namespace qrl::python
