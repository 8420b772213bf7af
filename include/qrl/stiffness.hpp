#pragma once
// The relaxed (effective) elastic stiffness of a periodic spring network at its stress-free
// reference state, exactly: C = (B − Ξᵀ·H⁻¹·Ξ)/V, with H the Hessian of the energy in the particle
// displacements (translations removed by fixing particle 0), Ξ the non-affine force matrix
// (mixed displacement–strain derivative) and B the Born term (second strain derivative under affine
// deformation), V the box volume. Voigt order and engineering shear as in qrl/elasticity.hpp.
// Units: C is energy per volume in the network's units (bond stiffness / length, e.g. N/m² = Pa
// for k in N/m and lengths in m; c_L/d for a quasi-random lattice in its default units). It is
// the stiffness at the reference state, for small strains of the periodic box (linear response).
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"
#include "qrl/names.hpp"
#include "qrl/network.hpp"
#include "qrl/ordering.hpp"

namespace qrl {

enum class Components {
  all,    // the full 6×6 C (six right-hand sides)
  cubic,  // three strains, ε_11, ε_22 + ε_33 and ε_12: the paper's C11 = C_11, C12 = (C_21 + C_31)/2
          // and C44 = C_66 (qrl::PaperConstants), variationally; no other entry of C
};

enum class LinearSolver {
  automatic,  // by measurement: CG except for tiny systems; CHOLMOD where stability needs proof
  cholmod,    // sparse Cholesky (supernodal), the exact reference
  cg,         // block-Jacobi preconditioned conjugate gradients
  petsc,      // a quasi-random lattice across MPI ranks: PETSc's CG with algebraic multigrid, each
              // rank connecting and assembling a slab of the box (run_ensemble, qrl-stiffness
              // --solver petsc; issue 17). Not for static_stiffness of a given network.
};

// The preconditioner of CG.
enum class CgPreconditioner {
  two_level,     // block Jacobi plus a coarse correction on spatial aggregates of ~32 particles,
                 // factorised by CHOLMOD, following strong springs under stiffness contrast
                 // (measured: ~27 iterations per strain column at N = 8 … 20, against 100–240 for
                 // block Jacobi)
  block_jacobi,  // the 3×3 particle blocks alone
  jacobi,        // the diagonal alone (for comparison)
};

// How the stability of H was established (StiffnessDiagnostics::stability):
enum class Stability {
  cholesky,      // H positive definite, proven by the factorisation
  construction,  // every stiffness ≥ 0, so H = Σ k·g⊗g is positive semi-definite, and no particle
                 // is under-coordinated; CG converged
  cg_curvature,  // negative stiffnesses, CG met no direction of non-positive curvature: a
                 // necessary condition only (use the cholmod solver for proof)
  not_examined,  // the cross-checks (dynamic relaxation, nonlinear minimisation) do not examine it
};

// Names as the command line and the JSON spell them: "all", "cubic"; "auto", "cholmod", "cg", "petsc";
// "two-level", "block-jacobi", "jacobi"; "metis", "amd"; "cholesky", "construction", "cg-curvature"
// and "" (not_examined). from_string returns false (and leaves *value alone) for any other text.
const char* to_string(Components value);
const char* to_string(LinearSolver value);
const char* to_string(CgPreconditioner value);
const char* to_string(Ordering value);
const char* to_string(Stability value);
bool from_string(const std::string& text, Components* value);
bool from_string(const std::string& text, LinearSolver* value);
bool from_string(const std::string& text, CgPreconditioner* value);
bool from_string(const std::string& text, Ordering* value);
bool from_string(const std::string& text, Stability* value);
// The names of each choice, in order (qrl/names.hpp): the tools' lists of allowed values.
template <>
std::vector<std::string> names_of<Components>();
template <>
std::vector<std::string> names_of<LinearSolver>();
template <>
std::vector<std::string> names_of<CgPreconditioner>();
template <>
std::vector<std::string> names_of<Ordering>();

struct StaticOptions {
  Components components = Components::all;
  LinearSolver solver = LinearSolver::automatic;
  // The accuracy promised: the estimated relative error of C, max|ΔC_ij| / max|C_ij|, is at most
  // 100·cg_tolerance² (1e-6 → 1e-10; promised_relative_error()). CG stops when, column by column,
  // ‖HU − Ξ‖ ≤ max(cg_tolerance·‖Ξ‖, absolute floor) and its estimate of the energy-norm error
  // meets the promise; C is computed as a sum of relaxed spring energies (variational: its error
  // is the energy norm of U's error, quadratic in the residual). A result whose error estimate
  // exceeds the promise is never returned: `automatic` then falls back to CHOLMOD (up to
  // cholmod_fallback_max_unknowns), otherwise qrl::SolverFailure names the estimate.
  // Measured on QRLs (k_dev 0.67, N = 10) the error is ≈ 30·cg_tolerance².
  double cg_tolerance = 1e-6;
  int cg_max_iterations = 20000;
  CgPreconditioner cg_preconditioner = CgPreconditioner::two_level;
  // `automatic` picks CHOLMOD below cg_min_unknowns (3N − 3; measured: below this size the
  // factorisation is as fast as CG) and, when some stiffness is negative, up to
  // cholmod_max_unknowns_negative: there H is not positive semi-definite by construction and
  // only a factorisation proves it definite. Above, CG checks curvature only (see
  // StiffnessDiagnostics::stability).
  long cg_min_unknowns = 3000;
  long cholmod_max_unknowns_negative = 60000;
  // `automatic` falls back to CHOLMOD when CG cannot meet the promised accuracy (strong stiffness
  // contrast) up to this many unknowns (N = 20: 95 997 unknowns, ~6 GB and ~70 s for the factor).
  long cholmod_fallback_max_unknowns = 100000;
  Ordering ordering = Ordering::metis;
  // Polled before each step and at every CG iteration (qrl/error.hpp); empty: never interrupted.
  InterruptCheck interrupt;

  // Checked by static_stiffness before any work (as Ceres's Options::IsValid): false, with the
  // option, its value and the allowed range in *why (when given), for a tolerance outside (0, 1)
  // or a count below 1.
  bool is_valid(std::string* why = nullptr) const;
};

struct StiffnessDiagnostics {
  bool relaxed = true;      // false when Ξ vanished (inversion-symmetric lattice): C = Born term
  std::string solver;       // "cholmod", "cg", "petsc" or "none"
  Stability stability = Stability::not_examined;  // how the stability of H was established
  double residual = 0;      // ‖HU − Ξ‖_F / ‖Ξ‖_F (0 when not relaxed)
  double rcond = 0;         // CHOLMOD's reciprocal condition estimate (NaN for CG)
  double min_eigenvalue_C = 0;  // NaN when C is not complete (Components::cubic)
  double asymmetry = 0;     // max|C − Cᵀ| before symmetrization (cubic: of SᵀCS, the solved strains)
  int iterations = 0;       // CG iterations, summed over the right-hand sides
  long hessian_nonzeros = 0;  // entries of H in its 3×3 blocks, both triangles (translations removed)
  long factor_nonzeros = 0;   // entries of the Cholesky factor (CHOLMOD only)
  double factor_flops = 0;
  double xi_norm = 0;         // ‖Ξ‖_F
  // Evidence of accuracy, each relative to max|C_ij|: `solver_error` estimates the error of the
  // linear solve (CG: max of its energy-tail estimate and rᵀM⁻¹r over the smallest Ritz value;
  // CHOLMOD: rᵀH⁻¹r from one refinement step), `rounding_error` the round-off of the spring sum;
  // `error_estimate` is their sum. Estimates, not bounds: the smallest Ritz value estimates
  // λ_min(M⁻¹H) from above (docs/conventions.md §6). NaN where a method has none (the dynamic
  // cross-check). A returned result has solver_error ≤ max(promised_relative_error(),
  // 10·rounding_error) (a tolerance cannot buy more than double precision gives) and
  // rounding_error ≤ 1e-8 (beyond that the springs' contributions cancel too much).
  double error_estimate = 0, solver_error = 0, rounding_error = 0;
  std::string fallback;       // why `automatic` left CG for CHOLMOD ("" if it did not)
};

struct StiffnessTimings {
  double assemble = 0, analyse = 0, factorize = 0, solve = 0, born = 0, total = 0;  // seconds
};

struct StiffnessResult {
  // Symmetrized. An entry not measured is NaN: with Components::cubic every entry but C_11 and
  // C_66 (C_21 and C_31 are solved only as their sum, which `paper` carries as C12).
  Matrix6d C = Matrix6d::Zero();
  bool complete = true;  // every entry of C measured (Components::all)
  PaperConstants paper;  // the paper's constants: paper_constants(C) when complete, else as solved
  StiffnessDiagnostics diagnostics;
  StiffnessTimings timings;
};

// Throws qrl::InvalidInput for LinearSolver::petsc (which solves a lattice across ranks, not a given
// network), for an invalid network or one not at rest (a spring whose rest value
// differs from its current value by more than 1e-9 relative), qrl::UnstableLattice if H is not
// positive definite (floppy or unstable) or C is not, qrl::SolverFailure if CG does not converge.
StiffnessResult static_stiffness(const Network& network, const StaticOptions& options = {});

// One line: the paper's constants, how much of C was measured, the error estimate, the solver and
// how stability was shown, the CG iterations and the wall time, e.g.
// "C11 7.77257 C12 2.66344 C44 2.55361 (full C); error estimate 6.4e-14 (cholmod, stability
// cholesky); 1.65 s".
std::string brief_report(const StiffnessResult& result);

// The moduli of a result: analyze(C) (cubic averages, Voigt/Reuss/Hill, A^U) when C is complete,
// else analyze_paper(paper) (the paper's constants; the averages NaN).
Moduli analyze(const StiffnessResult& result);

// The relative error of C that static_stiffness promises with these options: 100·cg_tolerance².
double promised_relative_error(const StaticOptions& options);

}  // namespace qrl
