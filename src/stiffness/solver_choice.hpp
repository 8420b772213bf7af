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

}  // namespace qrl::internal
