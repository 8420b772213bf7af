#pragma once
// What a stiffness computation will need in memory, asked before it is run: the tools refuse a
// run that cannot fit with it, and a caller (Python included) can size its own runs. For a
// network in hand, when the route factorises the Hessian, the factor's size comes from CHOLMOD's
// symbolic analysis of that network's Hessian (exact); for lattice parameters, before any lattice
// exists, from a law fitted to such analyses. Calibrated against fresh peaks of qrl-stiffness and
// qrl-fracture (data/memory_peaks.csv, tests/stiffness/memory_estimate_test.cpp): every one within
// −16 % … +18 % at N = 4 … 80, promised within ±25 % (--solver petsc per rank, N = 20 … 60 on 1 … 3
// ranks: +1 … +15 %, tests/app/memory_refusal_test.cpp).
#include <string>
#include <vector>

#include "qrl/lattice_parameters.hpp"
#include "qrl/names.hpp"
#include "qrl/network.hpp"
#include "qrl/stiffness.hpp"

namespace qrl {

// How C is computed (qrl-stiffness --method): the exact linear response or one of its cross-checks.
enum class StiffnessMethod {
  static_response,  // "static": static_stiffness (CHOLMOD, block CG or PETSc as StaticOptions say)
  dynamic,          // "dynamic": dynamic_stiffness (leapfrog with friction)
  nonlinear,        // "nonlinear": nonlinear_stiffness (Ceres minimisation)
};
const char* to_string(StiffnessMethod value);
bool from_string(const std::string& text, StiffnessMethod* value);
template <>
std::vector<std::string> names_of<StiffnessMethod>();

struct MemoryOptions {
  StiffnessMethod method = StiffnessMethod::static_response;
  StaticOptions solver;   // the static route's linear solver, as it will be configured
  int realizations = 1;   // lattices: realizations computed (static: min(realizations, threads) at once)
  int threads = 1;        // threads in all, as run_ensemble's (0: all cores)
  // quasi_static_fracture instead of a stiffness (method and solver are then not read): its
  // CHOLMOD factor, kept and modified by rank-one updates, and each spring's response.
  bool fracture = false;
  // False, with the field, its value and the allowed range in *why (when given), for
  // realizations < 1 or threads < 0.
  bool is_valid(std::string* why = nullptr) const;
};

struct MemoryEstimate {
  double resident_bytes = 0;       // peak resident memory of the whole process, bytes
  double address_space_bytes = 0;  // what it maps in all, bytes (for RLIMIT_AS): the resident
                                   // part, the libraries, thread stacks, malloc arenas, BLAS buffers
  double factor_bytes = 0;         // of resident_bytes: one realization's Cholesky factor of the
                                   // fine Hessian with CHOLMOD's workspace (0 when not factorised)
  bool cholmod = false;            // the fine Hessian is factorised
  bool factor_analysed = false;    // factor_bytes from CHOLMOD's analysis of this network's Hessian
                                   // (false: from the fitted law, or no factor)
  std::string route;               // e.g. "static, CHOLMOD"
};

// A generated lattice (particles 4N³, springs per particle from the FCC's continuum density).
// Throws qrl::InvalidInput for invalid parameters or options.
MemoryEstimate estimate_memory(const QrlParameters& lattice, const MemoryOptions& options = {});
// A network in hand, one realization (options.realizations is not read). When the route
// factorises, this assembles the Hessian's pattern and runs CHOLMOD's symbolic analysis (at N = 10
// 0.11 s, against 1.41 s for the factorisation). Throws qrl::InvalidInput for invalid options.
MemoryEstimate estimate_memory(const Network& network, const MemoryOptions& options = {});

}  // namespace qrl
