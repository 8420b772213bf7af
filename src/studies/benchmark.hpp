#pragma once
// The cases of qrl-bench: every route to C on one generated lattice, measured stage by stage, so
// that the routes can be compared side by side (tools/qrl_bench.cpp runs each case in a child
// process of its own, for its peak memory; app/bench_run.hpp).
//
// Routes ("solvers"), by name:
//   cholmod-metis, cholmod-amd         static_stiffness, CHOLMOD with that fill-reducing ordering
//   cg-two-level, cg-block-jacobi,     static_stiffness, block CG with that preconditioner
//   cg-jacobi
//   cg-ic                              CG with Eigen's incomplete Cholesky, one column at a time
//                                      (the classic scalar route, for comparison)
//   dynamic-<tol>                      the paper's dynamic relaxation, central differences,
//                                      stopped at a relative stress change of tol per window
//   reference                          two-level CG at tolerance 1e-13: the most exact result of
//                                      a size when CHOLMOD did not run
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::internal {

// The fixed route names (not dynamic-<tol>, not reference), in qrl-bench's order.
const std::vector<std::string>& bench_solver_names();

// What one case measured. Times in s: generate = the quasi-random sites, springs = connecting
// them; the solve's own stages in result.timings. For cg-ic only C, timings assemble, analyse
// (the incomplete factorisation), solve and total, and diagnostics iterations (summed over the
// six columns), hessian_nonzeros and residual (‖HU − Ξ‖_F / ‖Ξ‖_F) are set; for dynamic-<tol>
// only C, timings solve = total (the wall time) and iterations = the time steps in all.
struct BenchMeasurement {
  int particles = 0;
  long bonds = 0, angles = 0;
  double generate = 0, springs = 0;
  StiffnessResult result;
};

// Realization 0 of `lattice` (validated by the caller), solved by `solver` (a name above); tol:
// the CG relative residual tolerance of the static and cg-ic routes. Throws what the route
// throws (qrl::SolverFailure, qrl::UnstableLattice, std::bad_alloc, ...).
BenchMeasurement measure_bench_case(const QrlParameters& lattice, const std::string& solver,
                                    double tol);

// CG with Eigen's incomplete Cholesky, column by column, to relative residual tol.
StiffnessResult incomplete_cholesky_cg(const Network& network, double tol);

// Whether a route is skipped at this size: CHOLMOD above max_cholmod cells, and the slow routes
// (all but CHOLMOD and two-level CG) above max_slow, where they would take too long.
bool bench_case_skipped(int cells, const std::string& solver, int max_cholmod, int max_slow);

// The error of C against the reference of its size: the largest absolute difference of the
// paper's constants C11, C12, C44 (qrl::paper_constants, what the dynamic load cases measure)
// relative to the largest of the reference's.
double bench_relative_error(const Matrix6d& C, const Matrix6d& reference);

}  // namespace qrl::internal
