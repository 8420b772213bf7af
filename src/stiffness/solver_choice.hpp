#pragma once
// Which linear solver a static solve uses: static_stiffness asks it before it solves, and the
// memory estimate asks it to know whether a factor will be held — one rule, so they cannot part.
#include "qrl/stiffness.hpp"

namespace qrl::internal {

// `automatic`: CHOLMOD for small systems (below cg_min_unknowns) and, while that is affordable (up
// to cholmod_max_unknowns_negative), to prove a network with negative stiffnesses stable; CG
// otherwise. Any other choice is returned as given. (CG's fallback to CHOLMOD, when it cannot meet
// its promise, is decided later, by the solve.)
LinearSolver chosen_solver(const StaticOptions& options, long unknowns, bool negative_stiffness);

// The nonlinear check's least-squares route (Levenberg–Marquardt) solves its steps by CGNR above
// this many unknowns (3 per particle), by sparse Cholesky (Ceres, CHOLMOD) up to it: asked by
// nonlinear_stiffness and by the memory estimate.
constexpr long kLeastSquaresCholeskyMaxUnknowns = 3000;
inline bool least_squares_uses_cgnr(long particles) { return 3 * particles > kLeastSquaresCholeskyMaxUnknowns; }

}  // namespace qrl::internal
