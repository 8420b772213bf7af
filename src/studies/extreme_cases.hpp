#pragma once
// Stiff and extreme cases of the static stiffness (issue 4 §5), as data: each case is solved by
// static_stiffness with CHOLMOD and either accepted — and then shown by diagnostics and
// independent checks to be accurate — or refused with a clear message. qrl-extreme writes the
// result as docs/extreme_cases.md (src/app/extreme_report.hpp);
// tests/studies/extreme_cases_test.cpp asserts the same cases at N = 3–4, with the building
// blocks declared at the end. The checks:
//   LD        the same C from H, Ξ, B assembled in long double straight from the network and a
//             dense long-double Cholesky (studies/extended_precision.hpp): independent of the
//             double assembly, of CHOLMOD and of CG, and 2000× more precise;
//   CG        static CG at tolerance 1e-12 against the CHOLMOD answer;
//   NL        the nonlinear path (Ceres at ±1e-4: least squares for non-negative stiffnesses,
//             LBFGS otherwise), O(ε²) ≈ 1e-8 plus the minimiser's tolerance;
//   exact     the closed form of the perfect FCC (conventions §7), or the exact scaling law of C;
//   dyn       the dynamic path (a cross-check with the paper's time step and friction).
// All moduli are in c_L/d (the lattice's bond stiffness over its nearest-neighbour distance),
// angle-spring stiffnesses c_phi0 in c_L·d², lengths (L_min, a_cut) in d.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network.hpp"

namespace qrl::internal {

// One independent check of an accepted C.
struct ExtremeCheck {
  // LD, CG, NL(LS), NL(LBFGS), NL, exact, scaling, NL scaling, dyn, dyn scaling; for the
  // contrast cases auto, CHOLMOD, CG (each static solver against the long-double spring sum).
  std::string name;
  bool ran = false;  // false: the check could not be made (note says why); not a failure
  double value = std::numeric_limits<double>::quiet_NaN();  // max|C − C_check| / max|C_check|
  double bound = std::numeric_limits<double>::quiet_NaN();  // accepted when value <= bound
  std::string note;  // why it did not run, or what else it measured (steps, plain ε errors)
  bool ok() const { return !ran || value <= bound; }
};

// One case of the report.
struct ExtremeOutcome {
  std::string group, name;
  // "accurate": static succeeded and every check is within its bound; "refused": static threw
  // (message holds the error kind and text); "WRONG": accepted but a check failed, or accepted
  // where a refusal was expected — solved silently wrong, a bug.
  std::string outcome;
  // Cubic moduli of the accepted C (c_L/d; ν and η dimensionless), CHOLMOD's relative residual
  // ‖HU − Ξ‖/‖Ξ‖ and rcond (NaN when nothing was solved: C = Born term), and κ(H) = λ_max/λ_min
  // from the dense eigenvalues with particle 0 removed (NaN unless H is positive definite or
  // when not computed). NaN means "not available".
  double C11 = std::numeric_limits<double>::quiet_NaN();
  double nu = std::numeric_limits<double>::quiet_NaN();
  double eta = std::numeric_limits<double>::quiet_NaN();
  double residual = std::numeric_limits<double>::quiet_NaN();
  double rcond = std::numeric_limits<double>::quiet_NaN();
  double kappa = std::numeric_limits<double>::quiet_NaN();
  std::vector<ExtremeCheck> checks;
  std::string message;
};

// Where the lattice turns unstable for negative c_phi0, both by bisection on c_phi0 (40 halvings
// between a stable and an unstable value):
//   c_H*  CHOLMOD's verdict on H alone: below it H is indefinite;
//   c_C*  static_stiffness accepts (H positive definite and C positive definite). As H nears
//         singularity from the stable side, a soft mode that couples to strain makes
//         ΞᵀH⁻¹Ξ → +∞, so C loses positive definiteness first, at a slightly less negative
//         c_phi0 (c_C* ≥ c_H*); a soft mode that does not couple leaves c_C* = c_H*.
struct StabilityThreshold {
  int cells = 0;
  double lmin = 0;  // L_min of the angle springs, in d
  double hessian = std::numeric_limits<double>::quiet_NaN();    // c_H*, c_L·d²
  double stiffness = std::numeric_limits<double>::quiet_NaN();  // c_C*, c_L·d²
  // The long-double confirmation (cells ≤ 4 only: dense), "H: yes, C: yes" with **no** for a
  // threshold it contradicts; empty when not made.
  std::string ld;
  double nu_near = std::numeric_limits<double>::quiet_NaN();  // ν at 0.99·c_C*
  std::string note;  // why a threshold is missing (stable down to c_phi0 = −1000)
};

struct ExtremeStudyOptions {
  int cells = 4;           // cells per side of the case lattices (the LD check is dense: ≤ 5)
  std::uint64_t seed = 1;  // realization 0 of this seed
  // N of the stability bisection. The cases relative to c_C* and c_H* are made only when it
  // contains `cells`.
  std::vector<int> bisect_cells = {4, 5, 6};
  // Called with the name of each case before it is solved, and with each bisection's result.
  std::function<void(const std::string&)> progress;
  // Called after each group of cases with all rows so far (the report's progress table).
  std::function<void(const std::vector<ExtremeOutcome>&)> group_done;
};

struct ExtremeStudy {
  int cells = 0;
  std::uint64_t seed = 0;
  // Groups in order: k_dev, c_phi0, c_phi0 < 0, a_cut, units, contrast.
  std::vector<ExtremeOutcome> rows;
  std::vector<StabilityThreshold> thresholds;  // per L_min (1.7, then 1.0 d), per bisect_cells
  int wrong() const;  // rows neither accurate nor refused
};

ExtremeStudy run_extreme_cases(const ExtremeStudyOptions& options);

// ---------------------------------------------------------------------------------------------
// Building blocks, shared with tests/studies/extreme_cases_test.cpp.

// The case lattice: k_dev (in d), c_phi0 (c_L·d²), L_min (d) on the defaults of QrlParameters
// (a_cut = 1.9 d, c_L = d = 1).
QrlParameters extreme_lattice(int cells, std::uint64_t seed, double kdev = 0.67, double cphi0 = 0.0,
                              double lmin = 1.7);

// The cubic tensor of C (C11 = C_11, C12 = mean(C_21, C_31), C44 = C_66) as the paper's load
// cases measure it: for comparing with the nonlinear and dynamic paths at LoadCases::paper.
Matrix6d cubic_part(const Matrix6d& full);

// C of the perfect FCC lattice with unit bonds (conventions §7: C = C_Born in closed form),
// c_L/d.
Matrix6d perfect_fcc_stiffness();

double min_eigenvalue(const Matrix6d& C);

// κ(H) = λ_max/λ_min of the Hessian with particle 0 removed, from the dense eigenvalues (NaN
// unless H is positive definite). Dense: small networks only.
double hessian_condition(const Network& network);

// CHOLMOD's verdict on H alone (particle 0 removed): whether its Cholesky factorisation succeeds.
bool hessian_positive_definite(const Network& network);

// c_H* and c_C* of the lattice with `cells` cells and angle springs from `lmin` (d), realization
// 0 of options.seed, k_dev = 0.67; reports through options.progress.
StabilityThreshold stability_threshold(const ExtremeStudyOptions& options, int cells, double lmin);

// v as %.{digits}e, "–" for NaN: how the report shows agreements and diagnostics.
std::string scientific_text(double v, int digits = 1);

}  // namespace qrl::internal
