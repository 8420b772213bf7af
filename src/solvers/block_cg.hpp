#pragma once
// Preconditioned conjugate gradients on several right-hand sides at once: every column runs its
// own CG recurrence, but the columns share each product with H, so the matrix is streamed once
// per iteration for all of them.
// Only the product with H is threaded (row by row, each row summed in a fixed order); reductions
// are serial, so results are bit-identical for any number of threads.
#include <Eigen/Core>
#include <vector>

#include "mechanics/block_sparse.hpp"
#include "solvers/preconditioner.hpp"

namespace qrl::internal {

struct BlockCgOptions {
  double tolerance = 1e-10;       // per column: ‖r‖ ≤ max(tolerance·‖b‖, absolute_floor)
  double absolute_floor = 0.0;    // SPEC §4: an absolute floor besides the relative tolerance
  int max_iterations = 20000;
};

struct BlockCgReport {
  std::vector<int> iterations;      // per column
  std::vector<double> residuals;    // final ‖r‖/‖b‖ per column (recurrence residual)
  bool converged = true;
  // Extreme Ritz values of the preconditioned operator M⁻¹H from the first column's Lanczos
  // tridiagonal: a condition estimate for the iterative route.
  double ritz_min = 0, ritz_max = 0;
};

// Solves H·X = B for symmetric positive definite H. Throws qrl::UnstableLattice on negative
// curvature (pᵀHp ≤ 0).
MultiVector block_cg(const BlockSparse3& H, const Preconditioner& M, const MultiVector& B,
                     const BlockCgOptions& options, BlockCgReport* report);

}  // namespace qrl::internal
