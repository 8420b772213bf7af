#pragma once
// The relaxed (effective) elastic stiffness of a periodic spring network at its stress-free
// reference state, exactly: C = (B − Ξᵀ·H⁻¹·Ξ)/V, with H the Hessian of the energy in the particle
// displacements (translations removed by fixing particle 0), Ξ the non-affine force matrix
// (mixed displacement–strain derivative) and B the Born term (second strain derivative under affine
// deformation), V the box volume. Voigt order and engineering shear as in qrl/elasticity.hpp.
#include <string>

#include "qrl/elasticity.hpp"
#include "qrl/network.hpp"

namespace qrl {

enum class Components {
  all,    // the full 6×6 C (six right-hand sides)
  cubic,  // only the ε_11 and ε_12 columns; C11, C12, C44 from them (cubic symmetry assumed)
};

enum class LinearSolver {
  automatic,  // CHOLMOD below `cg_threshold` unknowns, preconditioned CG above
  cholmod,    // sparse Cholesky (supernodal), the exact reference
  cg,         // block-Jacobi preconditioned conjugate gradients
};

struct StaticOptions {
  Components components = Components::all;
  LinearSolver solver = LinearSolver::automatic;
  // CG stops when ‖HU − Ξ‖ ≤ max(cg_tolerance·‖Ξ‖, absolute floor) column by column. The error
  // of C is of order cg_tolerance² relative (the relaxation term is a quadratic form in U).
  double cg_tolerance = 1e-10;
  int cg_max_iterations = 20000;
  long cg_threshold = 30000;  // unknowns (3N − 3) from which `automatic` picks CG
  // CHOLMOD fill-reducing ordering: "metis" or "amd".
  std::string ordering = "metis";
};

struct StiffnessDiagnostics {
  bool relaxed = true;      // false when Ξ vanished (inversion-symmetric lattice): C = Born term
  std::string solver;       // "cholmod", "cg" or "none"
  double residual = 0;      // ‖HU − Ξ‖_F / ‖Ξ‖_F (0 when not relaxed)
  double rcond = 0;         // CHOLMOD's reciprocal condition estimate (NaN for CG)
  double min_eigenvalue_C = 0;
  double asymmetry = 0;     // max|C − Cᵀ| before symmetrization
  int iterations = 0;       // CG iterations, summed over the right-hand sides
  long hessian_nonzeros = 0;  // stored entries of the (upper) Hessian
  long factor_nonzeros = 0;   // entries of the Cholesky factor (CHOLMOD only)
  double factor_flops = 0;
  double xi_norm = 0;         // ‖Ξ‖_F
};

struct StiffnessTimings {
  double assemble = 0, analyse = 0, factorize = 0, solve = 0, born = 0, total = 0;  // seconds
};

struct StiffnessResult {
  Matrix6d C = Matrix6d::Zero();  // symmetrized; with Components::cubic the cubic tensor
  StiffnessDiagnostics diagnostics;
  StiffnessTimings timings;
};

// Throws qrl::InvalidInput for an invalid network or one not at rest (a spring whose rest value
// differs from its current value by more than 1e-9 relative), qrl::UnstableLattice if H is not
// positive definite (floppy or unstable) or C is not, qrl::SolverFailure if CG does not converge.
StiffnessResult static_stiffness(const Network& network, const StaticOptions& options = {});

}  // namespace qrl
