#include "stiffness/static_evidence.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/text.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// Round-off in C beyond this relative size (springs whose contributions cancel) is refused: C would
// have fewer than eight good digits.
constexpr double kMaxRounding = 1e-8;

double c_scale_of(const RelaxedStiffness& relaxed) { return relaxed.solved.diagonal().cwiseAbs().maxCoeff(); }

// V·C from the products of the solved strains; for cubic only C_11 = s_0ᵀC s_0 and C_66 = s_2ᵀC s_2
// are entries of it (the others NaN: not measured).
Matrix6d stiffness_from_directions(Components components, const RelaxedStiffness& r) {
  if (components == Components::all) return r.solved;
  Matrix6d C = Matrix6d::Constant(std::numeric_limits<double>::quiet_NaN());
  C(0, 0) = r.solved(0, 0);
  C(5, 5) = r.solved(2, 2);
  return C;
}

// V·(C11, C12, C44) of the paper; for cubic solved(0, 1) = s_0ᵀC s_1 = C_21 + C_31.
PaperConstants paper_from_directions(Components components, const RelaxedStiffness& r) {
  if (components == Components::all) return paper_constants(0.5 * (r.solved + r.solved.transpose()));
  return {r.solved(0, 0), 0.5 * r.solved(0, 1), r.solved(2, 2)};
}

// The rounding of H's assembly under contrast, ≈ ε·contrast of the soft springs beside a stiff
// one; the energy form of C turns it into a relative error ≈ (ε·contrast)² (C is stationary in U).
double assembly_error(const StiffnessContrast& contrast) {
  const double assembly = 4.0 * std::numeric_limits<double>::epsilon() * contrast.value;
  return assembly * assembly;
}

[[noreturn]] void refuse_contrast(const StiffnessContrast& contrast, double accuracy, double promise) {
  throw SolverFailure("the stiffness contrast of the springs (largest/median " +
                      std::string(contrast.upper_bound ? "at most " : "") + significant(contrast.value) +
                      ") limits C in double precision to a relative accuracy of about " + significant(accuracy) +
                      ", above the promised " + significant(promise) +
                      ": H is too ill-conditioned for double precision");
}

// The relative error estimate of C (solver, assembly under contrast, round-off); refused where
// the springs' contrast leaves less than the promise.
void estimate_error(const StiffnessContrast& contrast, const RelaxationEvidence& s, double c_scale,
                    StiffnessDiagnostics& diag) {
  diag.solver_error = c_scale > 0 ? s.solver_error.maxCoeff() / c_scale : 0.0;
  if (diag.relaxed) {
    diag.solver_error += assembly_error(contrast);
    if (!(diag.solver_error <= s.promise_met)) refuse_contrast(contrast, diag.solver_error, s.promise_met);
  }
  diag.rounding_error = c_scale > 0 ? s.relaxed.rounding.maxCoeff() / c_scale : 0.0;
  diag.error_estimate = diag.solver_error + diag.rounding_error;
}

// The symmetrised C (when complete) and the smallest eigenvalue that shows it positive definite:
// of C itself when complete; else of SᵀCS on the solved strains, which a positive definite C
// implies (a necessary condition only).
double symmetrise(const Matrix6d& C, const RelaxedStiffness& relaxed, double to_user, StiffnessResult& result) {
  StiffnessDiagnostics& diag = result.diagnostics;
  if (result.complete) {
    diag.asymmetry = (C - C.transpose()).cwiseAbs().maxCoeff();
    result.C = 0.5 * (C + C.transpose());
    return diag.min_eigenvalue_C = Eigen::SelfAdjointEigenSolver<Matrix6d>(result.C).eigenvalues()(0);
  }
  diag.asymmetry = (relaxed.solved - relaxed.solved.transpose()).cwiseAbs().maxCoeff() * to_user;
  result.C = C;
  diag.min_eigenvalue_C = std::numeric_limits<double>::quiet_NaN();
  const Eigen::MatrixXd solved = 0.5 * (relaxed.solved + relaxed.solved.transpose()) * to_user;
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(solved).eigenvalues()(0);
}

}  // namespace

void require_conditioning_within(const StiffnessContrast& contrast, double promise) {
  const double assembly = assembly_error(contrast);
  if (!(assembly <= promise)) refuse_contrast(contrast, assembly, promise);
}

double RelaxationEvidence::relative_error() const {
  const double c_scale = c_scale_of(relaxed);
  return c_scale > 0 ? solver_error.maxCoeff() / c_scale : std::numeric_limits<double>::infinity();
}

double RelaxationEvidence::achievable() const {
  const double c_scale = c_scale_of(relaxed);
  return std::max(promise, c_scale > 0 ? 10.0 * relaxed.rounding.maxCoeff() / c_scale : 0.0);
}

void stiffness_with_diagnostics(const StiffnessContrast& contrast, const UnitScale& unit, double volume,
                                Components components, const RelaxationEvidence& evidence,
                                StiffnessResult& result) {
  StiffnessDiagnostics& diag = result.diagnostics;
  const auto t = Clock::now();
  // Back to the network's units: C scales as stiffness/length (powers of two: exact).
  const double to_user = unit.stiffness / unit.length / volume;
  const RelaxedStiffness& relaxed = evidence.relaxed;
  const Matrix6d C = stiffness_from_directions(components, relaxed) * to_user;
  estimate_error(contrast, evidence, c_scale_of(relaxed), diag);
  diag.xi_norm *= unit.stiffness * unit.length;
  if (!(relaxed.solved * to_user).allFinite())
    throw InvalidInput("the stiffness C overflows double precision in the network's units (stiffness "
                       "scale " + significant(unit.stiffness) + ", length scale " + significant(unit.length) +
                       "): choose units nearer 1");
  if (!(diag.rounding_error <= kMaxRounding))
    throw SolverFailure("round-off limits C to a relative accuracy of " + significant(diag.rounding_error) +
                        " (above " + significant(kMaxRounding) + "): the springs' contributions cancel");
  result.complete = components == Components::all;
  const PaperConstants paper = paper_from_directions(components, relaxed);
  result.paper = {paper.C11 * to_user, paper.C12 * to_user, paper.C44 * to_user};
  const double min_eigenvalue = symmetrise(C, relaxed, to_user, result);
  result.timings.born += seconds_since(t);
  if (!(min_eigenvalue > 0))
    throw UnstableLattice(std::string("the stiffness C is not positive definite (smallest eigenvalue ") +
                          (result.complete ? "" : "on the solved strains e11, e22+e33, e12 ") +
                          significant(min_eigenvalue) + "): the lattice is mechanically unstable");
}

}  // namespace qrl::internal
