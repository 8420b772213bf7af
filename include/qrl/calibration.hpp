#pragma once
// Calibration of a quasi-random lattice to target elastic moduli (Tsaplin & Kuzkin 2018, §3–4):
//   1. k_dev of isotropy (η = 1): given (default 0.67, the paper's and qrl's Fig. 3), or found by
//      a root find of η(k_dev) − 1 without angle springs;
//   2. the angular parameter for the target ν: below ν₀ (ν without angle springs, ≈ 0.255) the
//      angular stiffness c_φ0 ∈ [0, c_φ0,max] at L_min = 1.7 d (ν falls with c_φ0, Fig. 4); above
//      ν₀ the angle-shell bound L_min at c_φ0 = −0.11 c_L d² (ν rises as L_min falls, Fig. 5,
//      until the lattice turns unstable);
//   3. c_L for the target E: C is linear in c_L (c_φ0 is in units of c_L·d²), so
//      c_L = E_target / E(c_L = 1), E in units of c_L/d.
// Every evaluation is a static solve over all realizations with the same seed (common random
// numbers), so ν(x) is a deterministic, smooth (at large N) function and its root well defined.
// The roots are found with Brent's method inside brackets that are measured first.
#include <functional>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace qrl {

struct CalibrationOptions {
  // cells, a_cut, d, seed and k_dev (unless find_kdev) are used as given; c_φ0 and L_min are
  // calibrated; c_L is calibrated when target_E > 0, else kept.
  QrlParameters lattice;
  int realizations = 10;
  StaticOptions solver;
  int threads = 0;  // worker threads over realizations (0: all)

  double target_nu = 0.2;  // −1 < ν < 0.5
  double target_E = 0;     // > 0: in the units of c_L/d; 0: no target, c_L kept

  // Find k_dev: the first root of η(k_dev) = 1 (no angle springs) in [kdev_lower, kdev_upper], or,
  // where η stays above 1 there, the k_dev of its minimum (CalibrationResult::kdev_rule).
  bool find_kdev = false;
  double kdev_lower = 0.5, kdev_upper = 0.8;
  double kdev_tolerance = 1e-3;

  // ν < ν₀: c_φ0 ∈ [0, cphi0_max] at L_min = lmin_for_cphi0.
  double cphi0_max = 5.0;
  double lmin_for_cphi0 = 1.7;
  double cphi0_tolerance = 1e-3;  // in c_L·d²
  // ν > ν₀: L_min ∈ (instability limit, a_cut] at c_φ0 = cphi0_for_lmin. The bracket is found by
  // stepping L_min down from a_cut by lmin_step, to lmin_lowest at most; where the lattice turns
  // unstable first, the limit is located by bisection to lmin_limit_tolerance.
  double cphi0_for_lmin = -0.11;
  double lmin_step = 0.1;
  double lmin_lowest = 1.0;
  double lmin_limit_tolerance = 0.005;
  double lmin_tolerance = 1e-4;  // in d

  double nu_tolerance = 1e-4;  // the root finder stops when |ν − target| ≤ this
  int max_evaluations = 30;    // per root find

  // Called with a one-line message after every evaluation; may be empty.
  std::function<void(const std::string&)> progress;

  // Checked by calibrate before any work: false, with the option, its value and the allowed range
  // in *why (when given), for an invalid lattice (as calibrated: without angle springs), target,
  // bracket, tolerance or solver option.
  bool is_valid(std::string* why = nullptr) const;
};

// One ensemble solve of the calibration.
struct CalibrationEvaluation {
  std::string stage;        // "kdev", "nu0", "cphi0", "lmin", "final"
  QrlParameters lattice;
  bool stable = true;
  std::string message;      // why not stable
  Statistic eta, nu, E;     // E at this lattice's c_L
  double angles_per_particle = 0;  // realization 0
  std::string stability;    // StiffnessDiagnostics::stability of the realizations ('+' joined)
  double seconds = 0;
};

struct CalibrationResult {
  QrlParameters lattice;   // the calibrated parameters (c_L included)
  int realizations = 0;
  std::string branch;      // "none" (ν₀ is within nu_tolerance of the target), "cphi0", "lmin"
  Statistic eta, nu, E;    // achieved, at the calibrated lattice (E with the calibrated c_L)
  std::string kdev_rule = "given";  // "given", "crossing" (η = 1) or "minimum" (η's minimum > 1)
  double nu0 = 0;          // ν without angle springs at the calibrated k_dev
  double E_unit = 0;       // E at c_L = 1 (units of 1/d) of the calibrated lattice
  bool converged = true;   // the root finders met their tolerances
  std::vector<CalibrationEvaluation> evaluations;  // in the order made
  double wall_seconds = 0;
};

// Throws qrl::InvalidInput for invalid options, and for a target outside the reachable range:
// the message gives that range as measured at the bracket ends (ν at c_φ0 = cphi0_max and ν at
// the lowest stable L_min found), e.g. "... reachable is -0.06 <= nu <= 0.41 ...". Errors of the
// solves other than instability (SolverFailure) propagate.
CalibrationResult calibrate(const CalibrationOptions& options);

// The qrl-stiffness command line that recomputes the calibrated lattice (options that differ
// from qrl-stiffness's defaults for components and solver included).
std::string stiffness_command(const CalibrationResult& result, const StaticOptions& solver);

}  // namespace qrl
