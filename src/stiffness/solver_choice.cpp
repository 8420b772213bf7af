#include "stiffness/solver_choice.hpp"

namespace qrl::internal {

LinearSolver chosen_solver(const StaticOptions& options, long unknowns, bool negative_stiffness) {
  if (options.solver != LinearSolver::automatic) return options.solver;
  const bool small = unknowns < options.cg_min_unknowns;
  const bool prove = negative_stiffness && unknowns <= options.cholmod_max_unknowns_negative;
  return (small || prove) ? LinearSolver::cholmod : LinearSolver::cg;
}

}  // namespace qrl::internal
