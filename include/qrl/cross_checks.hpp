#pragma once
// Two independent cross-checks of the static stiffness (qrl/stiffness.hpp, conventions §4). Both strain
// the box and the particles by a small homogeneous strain, relax the full nonlinear energy (the
// same force loop as everything else) and read C off the virial stress:
//   dynamic_stiffness   - the paper's method (Tsaplin & Kuzkin 2018, Table 1): leapfrog
//                         integration with viscous friction until the stress stops changing;
//                         C column J = (σ(ε) − σ(0))/ε, one-sided, so it differs from the exact
//                         (linear) C by O(ε) relative from the nonlinearity of the springs.
//   nonlinear_stiffness - energy minimisation with Ceres at ±ε and central differences of the
//                         energy-conjugate stress: agrees with static to O(ε²) plus the
//                         minimiser's tolerance.
// Strains are Voigt (11, 22, 33, 23, 13, 12) with engineering shear, as in qrl/elasticity.hpp:
// load case J applies e_J = ε, i.e. F = I + ε·(sym. unit tensor of J), e.g. ε_12 = ε/2 for J = 5.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"
#include "qrl/names.hpp"
#include "qrl/network.hpp"

namespace qrl {


enum class LoadCases {
  paper,  // the paper's two: e_1 = ε and e_6 = ε, columns 1 and 6 of C (`columns`, the rest NaN).
          // `C` is then cubic_tensor of the paper's constants (qrl::paper_constants(columns)),
          // for comparisons only: it is not measured, and qrl-stiffness reports `columns`
  all,    // all six strains: the full 6×6 C, symmetrized (asymmetry reported)
};
// "paper", "all" (qrl-stiffness --load-cases, the JSON's load_cases).
const char* to_string(LoadCases value);
bool from_string(const std::string& text, LoadCases* value);
template <>
std::vector<std::string> names_of<LoadCases>();

// ---------------------------------------------------------------------------------------------
// Dynamic relaxation.

// The state of one relaxation run at a checkpoint (every `checkpoint_interval` steps and at the
// end); the C estimate as it would be if the run stopped here.
struct DynamicCheckpoint {
  int voigt = 0;          // load case J (0..5)
  double strain = 0;      // signed strain applied (−ε for the second run of central differences)
  long step = 0;
  double time = 0;        // simulated time, step·dt
  double wall_seconds = 0;  // since dynamic_stiffness started
  Vector6d stress = Vector6d::Zero();  // Cauchy stress σ = virial/V (Voigt), current step
  Vector6d column = Vector6d::Zero();  // estimate of column J of C from this stress
  double relative_change = 0;  // of the relevant components over the last window; NaN before
                               // the first full window
};

struct DynamicOptions {
  double strain = 1e-4;                     // ε, 0 < ε ≤ 0.1
  LoadCases load_cases = LoadCases::paper;
  // false (the paper): C_J = (σ(ε) − σ(0))/ε, error O(ε). true: two runs, ±ε,
  // C_J = (σ(ε) − σ(−ε))/(2ε), error O(ε²) (twice the cost).
  bool central_differences = false;
  // Converged when, over the last `window` steps, every relevant stress component varied (max −
  // min) by less than tolerance × the largest relevant |σ_I − σ_I(0)|. Relevant: σ_11, σ_22, σ_33
  // for J = 0 and σ_12 for J = 5 with LoadCases::paper; all six with LoadCases::all.
  double tolerance = 1e-8;
  long window = 1000;       // steps (the check slides in steps of max(1, window/10))
  long max_steps = 200000;  // per run; reaching it throws qrl::SolverFailure
  double mass = 1.0;        // m, every particle
  // The paper's scales: friction β = friction_factor·√(c_L·m), time step
  // dt = time_step_factor·π·√(d_min/d)·√(m/c_L).
  //   bond_stiffness  c_L; 0 = the median bond stiffness of the network (for a network read from
  //                   a file; for a generated lattice pass its c_L).
  //   dmin_over_d     d_min/d; 0 = c_L / (largest bond stiffness). For c_ij = c_L·d/d_ij that is
  //                   the shortest bond over d, so dt = 0.02π·√(m/k_max): the paper's step
  //                   measured on the stiffest bond (for a generated lattice pass 1 − k_dev, the
  //                   paper's bound on the shortest bond).
  double bond_stiffness = 0;
  double dmin_over_d = 0;
  double friction_factor = 1.0;
  double time_step_factor = 0.02;
  // Explicit values override the formulas above (0 = use them).
  double time_step = 0;
  double friction = 0;
  long checkpoint_interval = 100;  // steps between checkpoints (≥ 1)
  bool record_history = false;     // keep every checkpoint in DynamicResult::history
  // Called at every checkpoint (e.g. a convergence study); may be empty.
  std::function<void(const DynamicCheckpoint&)> checkpoint;
  // One-line progress messages (about every 10000 steps and at the end of each run); may be empty.
  std::function<void(const std::string&)> progress;
  // Polled at every step (qrl/error.hpp); empty: never interrupted.
  InterruptCheck interrupt;

  // Checked by dynamic_stiffness before any work (as StaticOptions::is_valid): false, with what
  // is out of range and the allowed range in *why (when given).
  bool is_valid(std::string* why = nullptr) const;
};

struct DynamicRun {
  int voigt = 0;
  double strain = 0;  // signed
  long steps = 0;
  double time = 0;
  double wall_seconds = 0;
  double relative_change = 0;  // at the stop
  Vector6d stress = Vector6d::Zero();  // σ at the stop
};

struct DynamicResult {
  Matrix6d C = Matrix6d::Zero();        // see LoadCases
  Matrix6d columns = Matrix6d::Zero();  // the measured columns as computed (others NaN)
  std::vector<int> measured;            // Voigt indices of the measured columns
  Vector6d reference_stress = Vector6d::Zero();  // σ(0), subtracted (zero up to round-off)
  double time_step = 0, friction = 0, bond_stiffness = 0, dmin_over_d = 0;
  double asymmetry = 0;  // max|C − Cᵀ| before symmetrization (LoadCases::all), else 0
  std::vector<DynamicRun> runs;
  std::vector<DynamicCheckpoint> history;  // when record_history
  long total_steps = 0;
  double wall_seconds = 0;
};

// Throws qrl::InvalidInput for an invalid network, one not at rest, or options out of range;
// qrl::SolverFailure if a run reaches max_steps without converging or diverges (non-finite stress:
// time step too large).
DynamicResult dynamic_stiffness(const Network& network, const DynamicOptions& options = {});

// ---------------------------------------------------------------------------------------------
// Nonlinear minimisation.

enum class NonlinearFormulation {
  automatic,       // least_squares when every stiffness is ≥ 0, else gradient_lbfgs
  gradient_lbfgs,  // ceres::GradientProblem + GradientProblemSolver (LBFGS) on the energy and
                   // its gradient: valid for any stiffness sign (negative c_phi0 included)
  least_squares,   // ceres::Problem, residuals √k·(r − r0) and √k_φ·(θ − θ0), Levenberg–Marquardt
                   // with sparse Cholesky (SuiteSparse) up to 3000 unknowns, above with CGNR
                   // (conjugate gradients on the normal equations, Jacobi preconditioner); only
                   // for non-negative stiffnesses. Measured at N = 8 (bonds, 6000 unknowns):
                   // 5.5 s for the four solves to a residual force ≤ 1e-9, where LBFGS needs
                   // ~50 s to stall at ~1e-7 and LM with sparse Cholesky ~46 s.
};

// "ceres GradientProblem (LBFGS)", "ceres least squares (LM)" or "automatic"
// (NonlinearResult::formulation also names the linear solver of LM).
std::string formulation_name(NonlinearFormulation formulation);

struct NonlinearOptions {
  // ε, 0 < ε ≤ 0.1: C_J = (4·D(ε) − D(2ε))/3, D(h) = (P(+h) − P(−h))/(2hV), P = virial·F⁻ᵀ (central
  // differences at ε and 2ε, Richardson-extrapolated: four solves per column)
  double strain = 1e-4;
  LoadCases load_cases = LoadCases::paper;
  NonlinearFormulation formulation = NonlinearFormulation::automatic;
  // Stop when the largest residual force component is below gradient_tolerance × the largest
  // force at the affinely strained start (the non-affine force, ∝ ε); the stress error is linear
  // in the residual force. Round-off sets floors (measured at ε = 1e-4, N = 3..8): the gradient's
  // own round-off (~1e-16·L·k per spring) gives ~1e-11 relative, which least_squares reaches;
  // LBFGS stops earlier, at ~1e-7..3e-6, once its line search can no longer see the energy
  // decrease through the energy's round-off (the energy, not the gradient, decides a Wolfe step).
  // That leaves C within ~5e-8 relative of static (ε² ≈ 1e-8 with least_squares).
  double gradient_tolerance = 1e-10;
  // After the solver stops (for whatever reason: tolerance, a line search that cannot decrease the
  // energy any more in double precision, iteration limit), the relative residual force must be
  // below this, else qrl::SolverFailure.
  double accept_tolerance = 1e-5;
  // The result is refused (qrl::SolverFailure) when its solver error estimate
  // (NonlinearResult::solver_error) exceeds this. 1e-5: what LBFGS delivers at its round-off
  // floor (residual force ~1e-7..1e-6, times max|C_Born|/max|C| ~ 3 for the lattices of the paper)
  // with a margin, far below the O(ε) = 1e-4 of the one-sided dynamic check, and 1e4 above what
  // least squares reaches (~1e-9). Stiffness contrast raises max|C_Born|/max|C| (about the
  // contrast itself): there LBFGS's answer is refused rather than returned several % off.
  double error_tolerance = 1e-5;
  int max_iterations = 200000;
  int lbfgs_rank = 20;
  std::function<void(const std::string&)> progress;  // may be empty
  // Polled at every minimiser iteration (qrl/error.hpp); empty: never interrupted.
  InterruptCheck interrupt;

  // Checked by nonlinear_stiffness before any work (as StaticOptions::is_valid): false, with what
  // is out of range and the allowed range in *why (when given).
  bool is_valid(std::string* why = nullptr) const;
};

struct NonlinearSolve {
  int voigt = 0;
  double strain = 0;  // signed
  int iterations = 0;
  std::string termination;           // Ceres' message
  double initial_force = 0;          // max |∂E/∂x| at the affine start
  double relative_force = 0;         // max |∂E/∂x| at the end / initial_force
  double seconds = 0;
  Vector6d stress = Vector6d::Zero();  // energy-conjugate P/V (Voigt, symmetrized pairs)
};

struct NonlinearResult {
  Matrix6d C = Matrix6d::Zero();        // see LoadCases
  Matrix6d columns = Matrix6d::Zero();  // the measured columns as computed (others NaN)
  std::vector<int> measured;
  std::string formulation;  // formulation used: "ceres GradientProblem (LBFGS)" or "ceres least
                            // squares (LM, sparse Cholesky)" / "(LM, CGNR)"
  // Error estimates, relative to max|C| over the measured columns (max|C_IJ − exact C_IJ|/max|C|):
  //   solver_error     = (5/3)·f·max|C_Born|/max|C|, f the largest relative residual force of the
  //                      solves: a residual force f·f0 moves the stress by Ξᵀ·H⁻¹·(f·f0)/V where
  //                      the initial force f0 = Ξ·e·h gave the relaxation (C_Born − C)·e·h; so
  //                      each central difference moves by ≲ f·max|C_Born − C| ≤ f·max|C_Born| (a
  //                      scale, not a bound: f need not be shaped like f0), the extrapolation
  //                      (4·D(ε) − D(2ε))/3 by ≲ 5/3 of that;
  //   truncation_error = max|D(2ε) − D(ε)|/3 / max|C|: the correction the extrapolation applies,
  //                      i.e. the O(ε²) truncation of D(ε), which the extrapolation's own O(ε⁴)
  //                      remainder is below by a factor ~ε² (conventions §4);
  //   error_estimate   = their sum (issue 25: the central difference alone, with a model of its
  //                      truncation, stated 2.1e-9 for an actual 5.9e-9 at N = 4, c_φ0 = 1).
  // Only solver_error is held to error_tolerance: the truncation is set by the chosen strain.
  double error_estimate = 0, solver_error = 0, truncation_error = 0;
  double asymmetry = 0;                 // max|C − Cᵀ| before symmetrization (LoadCases::all)
  std::vector<NonlinearSolve> solves;
  double wall_seconds = 0;
};

// Works in the network's natural units (internal::natural_units): a network scaled by powers of
// two gives the same C scaled back, and lengths or stiffnesses of 1e±150 neither overflow nor
// underflow. Throws qrl::InvalidInput (invalid network or options; least_squares with a negative
// stiffness), qrl::SolverFailure if a minimisation stops above accept_tolerance or the result's
// solver_error exceeds error_tolerance.
NonlinearResult nonlinear_stiffness(const Network& network, const NonlinearOptions& options = {});

}  // namespace qrl
