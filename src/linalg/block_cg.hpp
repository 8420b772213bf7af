#pragma once
// Preconditioned conjugate gradients on several right-hand sides at once: every column runs its
// own CG recurrence, but the columns share each product with H, so the matrix is streamed once
// per iteration for all of them.
// Only the product with H is threaded (row by row, each row summed in a fixed order); reductions
// are serial, so results are bit-identical for any number of threads.
#include <Eigen/Core>
#include <vector>

#include "qrl/error.hpp"

#include "linalg/block_sparse.hpp"
#include "linalg/preconditioner.hpp"

namespace qrl::internal {

struct BlockCgOptions {
  double tolerance = 1e-10;       // per column: ‖r‖ ≤ max(tolerance·‖b‖, absolute_floor)
  double absolute_floor = 0.0;    // conventions §4: an absolute floor besides the relative tolerance
  int max_iterations = 20000;
  // Error control in the energy norm (0: off). A column also has to meet
  //   estimated ‖x − x_k‖²_H ≤ energy_tolerance · max_j (c_j − b_jᵀx_j),
  // for the columns j < energy_offset.size() (the others meet the residual tolerance alone),
  // c_j = energy_offset[j] (for the stiffness: the Born term B_jj, so that c_j − b_jᵀx_j → V·C_jj,
  // the quantity whose relative error is promised). The estimate is the tail Σ_{i≥k} α_i·r_iᵀz_i
  // of the CG energy identity ‖x − x_k‖²_H = Σ_{i≥k} α_i·r_iᵀz_i (Hestenes–Stiefel; Strakoš &
  // Tichý 2002: it holds in finite precision too), extrapolated geometrically from the last terms.
  double energy_tolerance = 0.0;
  std::vector<double> energy_offset;
  // The column whose Lanczos coefficients give BlockCgReport::ritz_min/max.
  int lanczos_column = 0;
  // Only columns 0 … required_columns − 1 decide when CG stops and whether it converged (−1: all);
  // later ones ride along on the shared products (a probe for the Ritz values).
  int required_columns = -1;
  // A column whose energy estimate has not fallen by half in this many iterations has stagnated at
  // the attainable accuracy: CG stops there and reports it (BlockCgReport::stagnated).
  int stagnation_window = 200;
  // Polled at every iteration: true stops CG with qrl::Interrupted (qrl/error.hpp).
  InterruptCheck interrupt;
};

struct BlockCgReport {
  std::vector<int> iterations;      // per column
  std::vector<double> residuals;    // final ‖r‖/‖b‖ per column (recurrence residual)
  // Per column: the estimated ‖x − x_k‖²_H of the returned iterate (see energy_tolerance), and the
  // energy norm ‖x_k‖²_H ≈ b_jᵀx_k = Σ α_i·r_iᵀz_i it reached.
  std::vector<double> error_energy;
  std::vector<double> solution_energy;
  bool converged = true;   // every column met the residual tolerance
  // Some column met the residual tolerance but its energy estimate stopped falling before the
  // energy target (stagnation_window): the attainable accuracy in double precision.
  bool stagnated = false;
  // Extreme Ritz values of the preconditioned operator M⁻¹H from the Lanczos tridiagonal of
  // column BlockCgOptions::lanczos_column: a condition estimate for the iterative route.
  double ritz_min = 0, ritz_max = 0;
};

// Solves H·X = B for symmetric positive definite H. Throws qrl::UnstableLattice on negative
// curvature (pᵀHp ≤ 0).
// initial: a starting guess (nullptr: zero). The energy sums of the report then count from it.
// B is taken by value and becomes the residual's storage: a caller done with its right-hand sides
// moves them in (at N = 60 each n×8 block is 166 MB).
MultiVector block_cg(const BlockSparse3& H, const Preconditioner& M, MultiVector B,
                     const BlockCgOptions& options, BlockCgReport* report,
                     const MultiVector* initial = nullptr);

}  // namespace qrl::internal
