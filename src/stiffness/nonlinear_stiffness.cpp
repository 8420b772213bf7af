// The nonlinear cross-check (qrl/cross_checks.hpp): at e_J = ±ε minimise the full energy over the
// particle positions (particle 0 fixed: removes the translations) with Ceres, read the
// energy-conjugate stress P = virial·F⁻ᵀ and take central differences at ε and 2ε, extrapolated.
#include "stiffness/finite_strain.hpp"
#include "stiffness/solver_choice.hpp"

#include <ceres/ceres.h>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "mechanics/energy.hpp"
#include "mechanics/linear_response.hpp"
#include "mechanics/spring_terms.hpp"
#include "common/interrupt.hpp"
#include "common/text.hpp"
#include "linalg/cholmod_factor.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {
namespace {



// Σ of terms with Neumaier's compensation (Higham, Accuracy and Stability, §4.3): the error is
// ~1e-16 of Σ|term| instead of ~1e-16·√M of it for M terms.
class CompensatedSum {
 public:
  void add(double term) {
    const double t = sum_ + term;
    correction_ += std::abs(sum_) >= std::abs(term) ? (sum_ - t) + term : (term - t) + sum_;
    sum_ = t;
  }
  double value() const { return sum_ + correction_; }

 private:
  double sum_ = 0, correction_ = 0;
};

// Per bond, the affine arm F·a_ref and |F·a_ref|² − r0² = (|a_ref|² − r0²) + a_refᵀ(FᵀF − I)a_ref
// (the first ≈ 0: the reference is at rest), computed from the strain rather than as a difference
// of squares, so that it is exact to a few ulps of itself.
void affine_bonds(const SpringSystem& system, const Eigen::Matrix3d& F,
                  std::vector<Eigen::Vector3d>& affine_arm, std::vector<double>& offset) {
  const Eigen::Matrix3d D = F - Eigen::Matrix3d::Identity();  // exact: entries 0, ±ε, ±ε/2
  const Eigen::Matrix3d FtF_minus_I = D + D.transpose() + D.transpose() * D;
  const Eigen::Matrix3d reference_box = system.box.asDiagonal();
  affine_arm.clear();
  offset.clear();
  for (const PeriodicBond& bond : system.bonds) {
    const Eigen::Vector3d a = arm(system.positions, reference_box, bond.i, bond.j, bond.shift);
    const double r = a.norm();
    affine_arm.push_back(F * a);
    offset.push_back((r - bond.rest_length) * (r + bond.rest_length) + a.dot(FtF_minus_I * a));
  }
}

// Per angle spring, the affine arms F·a_ref, F·b_ref and θ(F·a_ref, F·b_ref) − θ0.
struct AffineAngle {
  Eigen::Vector3d a, b;
  double offset;
};
std::vector<AffineAngle> affine_angles(const SpringSystem& system, const Eigen::Matrix3d& F) {
  const Eigen::Matrix3d reference_box = system.box.asDiagonal();
  std::vector<AffineAngle> out;
  out.reserve(system.angles.size());
  for (const PeriodicAngle& spring : system.angles) {
    const Eigen::Vector3d a =
        F * arm(system.positions, reference_box, spring.vertex, spring.arm1, spring.shift1);
    const Eigen::Vector3d b =
        F * arm(system.positions, reference_box, spring.vertex, spring.arm2, spring.shift2);
    out.push_back({a, b, angle(a, b) - spring.rest_angle});
  }
  return out;
}

// θ(a + da, b + db) − θ(a, b) without cancellation: with z = a·b + i·|a×b| the difference is
// arg(z·conj(z′)), whose imaginary part |c|·(a·b) − (a′·b′)·|c′| (primes: displaced) is formed
// from the exact small differences c′ − c = da×b + a×db + da×db and a′·b′ − a·b.
double angle_change(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& da,
                    const Eigen::Vector3d& db) {
  const Eigen::Vector3d c = a.cross(b);
  const Eigen::Vector3d dc = da.cross(b) + a.cross(db) + da.cross(db);
  const double dot = a.dot(b), ddot = da.dot(b) + a.dot(db) + da.dot(db);
  const double nc = c.norm(), nc2 = (c + dc).norm();
  const double dnc = dc.dot(2 * c + dc) / (nc + nc2);  // |c′| − |c|
  const double im = dnc * dot - ddot * nc;
  const double re = (dot + ddot) * dot + nc2 * nc;
  return std::atan2(im, re);
}

// The energy as a function of the non-affine displacements u of particles 1..N−1 (particle 0
// stays at its affine position), in a fixed strained box; cost and gradient scaled by `scale`.
// It is the energy of evaluate_energy, computed so that its round-off is ~1e-16 of itself: LBFGS
// decides its steps on energy differences, and near the minimum those are ~f² (f the residual
// force), so the round-off of the energy sets the residual force where the Wolfe line search
// stalls. Computed the plain way (evaluate_energy), the energy carries three avoidable errors:
//   - each arm is x_j − x_i + B·s from absolute positions up to the box side L_box: an error
//     ~1e-16·L_box in the arm, i.e. ~1e-16·(L_box/r)/ε relative in the stretch r − r0 ~ ε·r;
//   - r − r0 itself cancels: another 1e-16/ε relative;
//   - the plain sum of M terms adds ~1e-16·√M of the energy.
// At N = 20 (32000 particles, 5e5 bonds) that noise is ~1e-13 of the energy, which stalls LBFGS at
// a residual force ~1e-5 of the initial one. Here a bond's stretch comes from
// q = |a|² − r0² = c + 2·a_aff·d + d·d, with a_aff = F·a_ref the affine arm, d = u_j − u_i the
// relative non-affine displacement and c = |a_aff|² − r0² computed once from the strain (not from
// a difference of squares), so every term of q is small and exact to a few ulps; stretch =
// q/(r + r0); an angle spring's bend likewise as (θ_aff − θ0) + angle_change(...). The terms are
// summed with compensation.
class StrainedEnergy final : public ceres::FirstOrderFunction {
 public:
  StrainedEnergy(const SpringSystem& system, const Eigen::Matrix3d& F, double scale)
      : system_(system), scale_(scale) {
    affine_bonds(system, F, affine_arm_, offset_);
    affine_angles_ = affine_angles(system, F);
  }

  int NumParameters() const override { return 3 * system_.particles - 3; }

  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    const int n = NumParameters();
    const auto displacement = [u](int p) {
      return p == 0 ? Eigen::Vector3d::Zero().eval()
                    : Eigen::Map<const Eigen::Vector3d>(u + 3 * (p - 1)).eval();
    };
    Eigen::Map<Eigen::VectorXd> g(gradient, gradient ? n : 0);
    if (gradient != nullptr) g.setZero();
    const auto add_force = [&](int p, const Eigen::Vector3d& f) {
      if (gradient != nullptr && p > 0) g.segment<3>(3 * (p - 1)) += scale_ * f;
    };
    CompensatedSum energy;
    for (size_t s = 0; s < system_.bonds.size(); ++s) {
      const PeriodicBond& bond = system_.bonds[s];
      const Eigen::Vector3d d = displacement(bond.j) - displacement(bond.i);
      const Eigen::Vector3d& a_aff = affine_arm_[s];
      const double q = offset_[s] + 2 * a_aff.dot(d) + d.squaredNorm();
      const double r0 = bond.rest_length;
      const double r = std::sqrt(r0 * r0 + q);
      const double stretch = q / (r + r0);
      energy.add(0.5 * bond.stiffness * stretch * stretch);
      const Eigen::Vector3d force = bond.stiffness * stretch / r * (a_aff + d);  // ∂E/∂arm
      add_force(bond.j, force);
      add_force(bond.i, -force);
    }
    for (size_t s = 0; s < system_.angles.size(); ++s) {
      const PeriodicAngle& spring = system_.angles[s];
      const AffineAngle& affine = affine_angles_[s];
      const Eigen::Vector3d uv = displacement(spring.vertex);
      const Eigen::Vector3d da = displacement(spring.arm1) - uv, db = displacement(spring.arm2) - uv;
      const double bend = affine.offset + angle_change(affine.a, affine.b, da, db);
      energy.add(0.5 * spring.stiffness * bend * bend);
      const Vector6d force = spring.stiffness * bend * angle_gradient(affine.a + da, affine.b + db);
      add_force(spring.arm1, force.head<3>());
      add_force(spring.arm2, force.tail<3>());
      add_force(spring.vertex, -force.head<3>() - force.tail<3>());
    }
    *cost = scale_ * energy.value();
    return std::isfinite(*cost);
  }

 private:
  const SpringSystem& system_;
  double scale_;
  std::vector<Eigen::Vector3d> affine_arm_;
  std::vector<double> offset_;
  std::vector<AffineAngle> affine_angles_;
};

void store(double* target, const Eigen::Vector3d& v) { Eigen::Map<Eigen::Vector3d>{target} = v; }

// One least-squares residual per spring: √k·(r − r0) for a bond, √k_φ·(θ − θ0) for an angle
// spring, on the displacement blocks (3 each) of the particles involved; the sum of squares over
// two is the energy evaluate_energy computes. Particle 0's block is held constant. A bond's
// stretch is computed as in StrainedEnergy (from q = |a|² − r0², without cancellation), for the
// same reason: LM accepts a step on the decrease of the cost.
class BondResidual final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  BondResidual(const PeriodicBond& bond, const Eigen::Vector3d& affine_arm, double offset)
      : affine_arm_(affine_arm), offset_(offset), rest_(bond.rest_length),
        root_k_(std::sqrt(bond.stiffness)) {}
  bool Evaluate(const double* const* p, double* residual, double** jacobians) const override {
    const Eigen::Vector3d d =
        Eigen::Map<const Eigen::Vector3d>(p[1]) - Eigen::Map<const Eigen::Vector3d>(p[0]);
    const double q = offset_ + 2 * affine_arm_.dot(d) + d.squaredNorm();
    const double r = std::sqrt(rest_ * rest_ + q);
    residual[0] = root_k_ * q / (r + rest_);
    if (jacobians != nullptr) {
      const Eigen::Vector3d n = root_k_ / r * (affine_arm_ + d);
      if (jacobians[0] != nullptr) store(jacobians[0], -n);
      if (jacobians[1] != nullptr) store(jacobians[1], n);
    }
    return std::isfinite(residual[0]);
  }

 private:
  Eigen::Vector3d affine_arm_;  // F·a_ref
  double offset_;               // |F·a_ref|² − r0²
  double rest_, root_k_;
};

class AngleResidual final : public ceres::SizedCostFunction<1, 3, 3, 3> {
 public:
  AngleResidual(const PeriodicAngle& spring, const AffineAngle& affine)
      : affine_(affine), root_k_(std::sqrt(spring.stiffness)) {}
  bool Evaluate(const double* const* p, double* residual, double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> uv(p[0]), u1(p[1]), u2(p[2]);
    const Eigen::Vector3d da = u1 - uv, db = u2 - uv;
    residual[0] = root_k_ * (affine_.offset + angle_change(affine_.a, affine_.b, da, db));
    if (jacobians != nullptr) {
      const Vector6d g = root_k_ * angle_gradient(affine_.a + da, affine_.b + db);
      if (jacobians[0] != nullptr) store(jacobians[0], -g.head<3>() - g.tail<3>());
      if (jacobians[1] != nullptr) store(jacobians[1], g.head<3>());
      if (jacobians[2] != nullptr) store(jacobians[2], g.tail<3>());
    }
    return std::isfinite(residual[0]);
  }

 private:
  AffineAngle affine_;
  double root_k_;
};

std::string describe(double v) { return significant(v, 3); }

// Ceres lists the initial state as iteration 0.
template <typename Summaries>
int iterations_of(const Summaries& iterations) {
  return std::max(0, static_cast<int>(iterations.size()) - 1);
}

struct Minimum {
  Eigen::VectorXd x;
  int iterations = 0;
  std::string termination;
};

// The stopping rules that Ceres' tolerances cannot express, checked after each iteration:
//   - (LBFGS) stop once the solve's own solver error estimate, (residual force / initial force)
//     × max|C_Born| / |column|, the column estimated one-sidedly from the current stress
//     (σ/ε, good to O(ε)), is below `target_error`: LBFGS converges linearly and slowly (~2000
//     iterations per decade of residual force at N = 12), so it stops where the result is good
//     enough rather than at its round-off floor (measured at N = 12, c_phi0 = −0.11: 195 s for one
//     solve to reach 1.3e-7);
//   - (least squares) stop when the largest force has not halved over `window` iterations: LM
//     then sits at the round-off floor of its cost (or, under stiffness contrast, crawls), and
//     the error estimate decides whether the result is good enough.
constexpr int kStagnationWindow = 100;  // LM iterations; converging solves need ~5–35

class StopRule final : public ceres::IterationCallback {
 public:
  StopRule(double force_unit, int window) : force_unit_(force_unit), window_(window) {}
  // For the error target: called every `period` iterations with the current state.
  std::function<double()> current_error;
  int period = 100;
  double target_error = 0;
  bool target_reached = false;
  // The caller's check (NonlinearOptions::interrupt): Ceres aborts, the caller throws.
  InterruptCheck interrupt;
  bool interrupted = false;

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (interrupt && interrupt()) {
      interrupted = true;
      return ceres::SOLVER_ABORT;
    }
    const double force = summary.gradient_max_norm / force_unit_;
    history_.push_back(force);
    ++iterations_;
    if (current_error && iterations_ % period == 0 && current_error() <= target_error) {
      target_reached = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    const size_t w = static_cast<size_t>(window_);
    if (window_ > 0 && history_.size() > w) {
      const double before = *std::min_element(history_.begin(), history_.end() - w);
      const double now = *std::min_element(history_.end() - w, history_.end());
      if (now > 0.5 * before) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  double force_unit_;
  int window_;
  long iterations_ = 0;
  std::vector<double> history_;
};

// LBFGS stops, whatever gradient_tolerance says, once its Wolfe line search can no longer see the
// energy decrease: near the minimum a step lowers the energy by ~f²/k, which falls below the
// energy's round-off (~1e-16 of the energy even as StrainedEnergy computes it) at f ~ 1e-8..1e-7
// of the initial force. A restart (fresh curvature pairs, fresh line search) sometimes gets
// further; up to kRestarts of them are tried while the residual force keeps falling.
constexpr int kRestarts = 8;

Minimum minimise_lbfgs(const SpringSystem& system, const Eigen::Matrix3d& F,
                       const Eigen::VectorXd& affine, double scale, double absolute_tolerance,
                       const std::function<double(const Eigen::VectorXd&)>& error_at,
                       const NonlinearOptions& options) {
  const Eigen::Index n = affine.size() - 3;
  const Eigen::Matrix3d B = F * system.box.asDiagonal();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  ceres::GradientProblem problem(new StrainedEnergy(system, F, scale));
  ceres::GradientProblemSolver::Options o;
  o.line_search_direction_type = ceres::LBFGS;
  o.line_search_type = ceres::WOLFE;
  o.max_lbfgs_rank = options.lbfgs_rank;
  // Scale the initial inverse Hessian by sᵀy/yᵀy (Nocedal & Wright 6.20): without it the steps
  // along the identity part keep the scale of the gradient, not of the displacement.
  o.use_approximate_eigenvalue_bfgs_scaling = true;
  o.min_line_search_step_size = 1e-20;
  o.max_num_iterations = options.max_iterations;
  o.gradient_tolerance = absolute_tolerance * scale;
  // Energy decrease and step length are no measure of how close the stress is: only the
  // gradient decides (these two are set so that they never trigger first).
  o.function_tolerance = 1e-300;
  o.parameter_tolerance = 1e-300;
  o.logging_type = ceres::SILENT;
  StopRule rule(scale, 0);
  rule.interrupt = options.interrupt;
  rule.target_error = 0.1 * options.error_tolerance;
  o.update_state_every_iteration = true;  // u is current when the rule looks at it
  o.callbacks.push_back(&rule);
  Minimum m;
  Eigen::VectorXd x = affine, g;
  rule.current_error = [&] {
    x.tail(n) = affine.tail(n) + u;
    return error_at(x);
  };
  double best = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt <= kRestarts; ++attempt) {
    ceres::GradientProblemSolver::Summary summary;
    const Eigen::VectorXd start = u;
    ceres::Solve(o, problem, u.data(), &summary);
    if (rule.interrupted) throw Interrupted("nonlinear minimisation (LBFGS): interrupted");
    m.iterations += iterations_of(summary.iterations);
    x.tail(n) = affine.tail(n) + u;
    evaluate_energy(system, B, x, &g);
    const double force = g.tail(n).lpNorm<Eigen::Infinity>();
    if (!(force < best)) {  // no better: keep the previous point
      u = start;
      break;
    }
    const bool improved_enough = force < 0.7 * best;
    best = force;
    // With function and parameter tolerances out of the way, "parameter tolerance" means a
    // zero step: the line search found no lower energy.
    m.termination = summary.message.rfind("Parameter tolerance", 0) == 0
                        ? "line search stalled at the energy's round-off"
                        : summary.message;
    if (attempt > 0) m.termination += " (after " + std::to_string(attempt) + " restarts)";
    o.max_num_iterations = std::max(1, options.max_iterations - m.iterations);
    if (rule.target_reached) m.termination = "estimated solver error below error_tolerance / 10";
    if (force <= absolute_tolerance || m.iterations >= options.max_iterations ||
        !improved_enough || rule.target_reached)
      break;
  }
  m.x = affine;
  m.x.tail(n) += u;
  return m;
}

bool uses_cgnr(const SpringSystem& system) { return internal::least_squares_uses_cgnr(system.particles); }

Minimum minimise_least_squares(const SpringSystem& system, const Eigen::Matrix3d& F,
                               const Eigen::VectorXd& affine, double absolute_tolerance,
                               const NonlinearOptions& options) {
  const Eigen::Index n3 = affine.size();
  std::vector<Eigen::Vector3d> affine_arm;
  std::vector<double> offset;
  affine_bonds(system, F, affine_arm, offset);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n3);
  ceres::Problem problem;
  auto block = [&u](int p) { return u.data() + 3 * p; };
  for (size_t s = 0; s < system.bonds.size(); ++s) {
    const PeriodicBond& bond = system.bonds[s];
    problem.AddResidualBlock(new BondResidual(bond, affine_arm[s], offset[s]), nullptr,
                             block(bond.i), block(bond.j));
  }
  const std::vector<AffineAngle> angles = affine_angles(system, F);
  for (size_t s = 0; s < system.angles.size(); ++s) {
    const PeriodicAngle& spring = system.angles[s];
    problem.AddResidualBlock(new AngleResidual(spring, angles[s]), nullptr, block(spring.vertex),
                             block(spring.arm1), block(spring.arm2));
  }
  for (int p = 0; p < system.particles; ++p)
    if (!problem.HasParameterBlock(block(p))) problem.AddParameterBlock(block(p), 3);
  problem.SetParameterBlockConstant(block(0));
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // CGNR rather than sparse Cholesky for large systems: each LM step needs only an inexact Newton
  // step, and factorising the normal matrix of a 3-d network fills in heavily (measured at N = 8,
  // 6000 unknowns: 5.5 s with CGNR, 46 s with SuiteSparse's Cholesky, same residual force).
  // Small systems keep Cholesky: cheap there, it reaches the gradient's round-off (~1e-11) and
  // copes with ill-conditioning (stiff angles, contrast) that slows CG down. The threshold is
  // static_stiffness's (CHOLMOD below 3000 unknowns).
  if (uses_cgnr(system)) {
    o.linear_solver_type = ceres::CGNR;
    o.preconditioner_type = ceres::JACOBI;
  } else {
    o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    // CHOLMOD's supernodes call BLAS: its buffer, and the factor, at most the dense triangle's
    // n(n+1)/2 values and row indices (below 3000 unknowns here, at most 54 MB).
    const double n = static_cast<double>(n3);
    require_blas_memory(12.0 * n * (n + 1) / 2, "the nonlinear minimisation's sparse Cholesky (Ceres, CHOLMOD)");
  }
  o.max_num_iterations = options.max_iterations;
  o.gradient_tolerance = absolute_tolerance;
  o.function_tolerance = 1e-300;
  o.parameter_tolerance = 1e-300;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  StopRule rule(1.0, kStagnationWindow);
  rule.interrupt = options.interrupt;
  o.callbacks.push_back(&rule);
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  if (rule.interrupted) throw Interrupted("nonlinear minimisation (least squares): interrupted");
  Minimum m;
  m.x = affine + u;
  m.iterations = iterations_of(summary.iterations);
  m.termination = summary.message.rfind("User callback", 0) == 0
                      ? "no progress: the largest force did not halve in " +
                            std::to_string(kStagnationWindow) + " iterations"
                      : summary.message;
  return m;
}

}  // namespace

}  // namespace qrl::internal

namespace qrl {

std::string formulation_name(NonlinearFormulation formulation) {
  switch (formulation) {
    case NonlinearFormulation::gradient_lbfgs: return "ceres GradientProblem (LBFGS)";
    case NonlinearFormulation::least_squares: return "ceres least squares (LM)";
    default: return "automatic";
  }
}

namespace {

// One nonlinear cross-check: the network in natural units (as static_stiffness: stresses come
// back times unit.stiffness/unit.length, forces times unit.stiffness·unit.length), its
// formulation, and the relaxations at the strains of every measured column.
class NonlinearRun {
 public:
  NonlinearRun(const Network& network, const NonlinearOptions& options)
      : options_(options), system_(internal::prepare_cross_check(network, "nonlinear_stiffness")) {
    using namespace internal;
    formulation_ = options.formulation;
    if (formulation_ == NonlinearFormulation::automatic)
      formulation_ = has_negative_stiffness(system_) ? NonlinearFormulation::gradient_lbfgs
                                                     : NonlinearFormulation::least_squares;
    if (formulation_ == NonlinearFormulation::least_squares && has_negative_stiffness(system_))
      throw InvalidInput("nonlinear_stiffness: the least-squares formulation needs non-negative "
                         "stiffnesses (residuals sqrt(k)*(r - r0)); use the LBFGS formulation");
    const UnitScale unit = natural_units(system_);
    rescale(system_, unit);
    stress_unit_ = unit.stiffness / unit.length;
    force_unit_ = unit.stiffness * unit.length;
    result_.formulation = formulation_name(formulation_);
    if (formulation_ == NonlinearFormulation::least_squares)
      result_.formulation = uses_cgnr(system_) ? "ceres least squares (LM, CGNR)"
                                               : "ceres least squares (LM, sparse Cholesky)";
    result_.measured = load_case_columns(options.load_cases);
    result_.columns.setConstant(std::numeric_limits<double>::quiet_NaN());
    volume_ = system_.box.prod();
    born_ = assemble_strain_response(system_).born.cwiseAbs().maxCoeff() / volume_;
    n_ = 3 * system_.particles - 3;
    // The energy is divided by the median |bond stiffness| for LBFGS, so that its Hessian is O(1)
    // in the length unit and the first (steepest-descent) step has about the right length.
    std::vector<double> k;
    for (const auto& b : system_.bonds) k.push_back(std::abs(b.stiffness));
    std::nth_element(k.begin(), k.begin() + static_cast<long>(k.size() / 2), k.end());
    stiffness_scale_ = k[k.size() / 2] > 0 ? k[k.size() / 2] : 1.0;
  }

  NonlinearResult run() {
    extrapolate();
    estimate_errors();
    result_.columns *= stress_unit_;
    result_.C = internal::assemble_stiffness(options_.load_cases, result_.columns, &result_.asymmetry);
    return std::move(result_);
  }

 private:
  // The minimum at the deformation F (box B = F·box) from the affine positions (the formulation's minimiser).
  internal::Minimum minimise(int J, const Eigen::Matrix3d& F, const Eigen::Matrix3d& B, const Eigen::VectorXd& affine,
                             double initial_force, double strain) const {
    using namespace internal;
    const double absolute = options_.gradient_tolerance * initial_force;
    Minimum m;
    if (!(initial_force > 0)) {
      // No non-affine force (e.g. every site an inversion centre): the affine state is the
      // minimum already.
      m.x = affine;
      m.termination = "no non-affine force at the affine state";
    } else if (formulation_ == NonlinearFormulation::gradient_lbfgs) {
      // The solve's error estimate at x (see StopRule): the column from the one-sided stress.
      const auto error_at = [&](const Eigen::VectorXd& x) {
        Eigen::VectorXd gx;
        const EnergyTerms at = evaluate_energy(system_, B, x, &gx);
        const Vector6d column = stress_to_voigt(at.virial * F.inverse().transpose()) / (volume_ * strain);
        double largest = 0;
        for (int I : relevant_components(options_.load_cases, J)) largest = std::max(largest, std::abs(column(I)));
        return gx.tail(n_).lpNorm<Eigen::Infinity>() / initial_force * born_ / largest;
      };
      m = minimise_lbfgs(system_, F, affine, 1.0 / stiffness_scale_, absolute, error_at, options_);
    } else {
      m = minimise_least_squares(system_, F, affine, absolute, options_);
    }
    return m;
  }

  // One relaxation at the signed strain of column J: its energy-conjugate stress (natural units),
  // the solve recorded in result.solves.
  internal::Vector6d stress_at(int J, double strain) {
    using namespace internal;
    const auto t = Clock::now();
    NonlinearSolve solve;
    solve.voigt = J;
    solve.strain = strain;
    const Eigen::Matrix3d F = voigt_deformation(J, solve.strain);
    const Eigen::Matrix3d B = F * system_.box.asDiagonal();
    const Eigen::VectorXd affine = affine_positions(system_, F);
    Eigen::VectorXd g;
    evaluate_energy(system_, B, affine, &g);
    const double initial_force = g.tail(n_).lpNorm<Eigen::Infinity>();
    solve.initial_force = initial_force * force_unit_;
    const Minimum m = minimise(J, F, B, affine, initial_force, solve.strain);
    const EnergyTerms terms = evaluate_energy(system_, B, m.x, &g);
    const double force = g.tail(n_).lpNorm<Eigen::Infinity>();
    solve.relative_force = initial_force > 0 ? force / initial_force : 0.0;
    largest_relative_force_ = std::max(largest_relative_force_, solve.relative_force);
    solve.iterations = m.iterations;
    solve.termination = m.termination;
    // ∂E/∂F at fixed reduced coordinates: Σ (∂E/∂arm) ⊗ (F⁻¹·arm) = virial·F⁻ᵀ.
    const Vector6d stress = stress_to_voigt(terms.virial * F.inverse().transpose()) / volume_;
    solve.stress = stress * stress_unit_;
    solve.seconds = seconds_since(t);
    if (!(solve.relative_force <= options_.accept_tolerance))
      throw SolverFailure("nonlinear_stiffness (" + result_.formulation + "), strain e_" + std::to_string(J + 1) +
                          " = " + describe(solve.strain) + ": the residual force is " +
                          describe(solve.relative_force) + " of the initial one after " +
                          std::to_string(m.iterations) + " iterations, above accept_tolerance " +
                          describe(options_.accept_tolerance) + " (" + m.termination + ")");
    if (options_.progress)
      options_.progress("nonlinear e_" + std::to_string(J + 1) + " = " + describe(solve.strain) + ": " +
                        std::to_string(m.iterations) + " iterations, residual force " +
                        describe(solve.relative_force) + ", " + describe(solve.seconds) + " s");
    result_.solves.push_back(solve);
    return stress;
  }

  // Richardson extrapolation of the central differences D(h) = (σ(+h) − σ(−h))/(2h) = C + a·h² +
  // b·h⁴ + … (σ(h) is smooth and the even powers cancel): C = (4·D(ε) − D(2ε))/3 + O(ε⁴), and the
  // correction it applies, D(ε) − C_extrapolated = (D(2ε) − D(ε))/3 = a·ε² + O(ε⁴), is the
  // truncation of D(ε) itself — an estimate of the extrapolation's error from above by a factor
  // ~a/(4b·ε²) (1e8 at ε = 1e-4 for a ~ b). Before (issue 25), D(ε) alone was returned with a
  // truncation model that measured 0.2× … 1× its error (N = 4, c_φ0 = 1: 2.1e-9 stated, 5.9e-9 actual).
  void extrapolate() {
    const double eps = options_.strain;
    for (int J : result_.measured) {
      internal::Vector6d difference[2];
      for (int step = 1; step <= 2; ++step) {
        const internal::Vector6d plus = stress_at(J, step * eps);  // in this order: the solves' record
        const internal::Vector6d minus = stress_at(J, -step * eps);
        difference[step - 1] = (plus - minus) / (2 * step * eps);
      }
      result_.columns.col(J) = (4 * difference[0] - difference[1]) / 3;
      largest_correction_ =
          std::max(largest_correction_, ((difference[1] - difference[0]) / 3).cwiseAbs().maxCoeff());
    }
  }

  // The error estimates of NonlinearResult, in natural units (they are ratios). Each D(h) moves by
  // ≲ f·max|C_Born| for residual forces f relative to the initial one (cross_checks.hpp), so the
  // extrapolation by ≲ (4 + 1)/3 of that.
  void estimate_errors() {
    using internal::describe;
    double largest_column = 0;
    for (int J : result_.measured) largest_column = std::max(largest_column, result_.columns.col(J).cwiseAbs().maxCoeff());
    if (largest_column > 0) {
      result_.solver_error = 5.0 / 3.0 * largest_relative_force_ * born_ / largest_column;
      result_.truncation_error = largest_correction_ / largest_column;
    } else {
      result_.solver_error = result_.truncation_error = std::numeric_limits<double>::infinity();
    }
    result_.error_estimate = result_.solver_error + result_.truncation_error;
    if (!(result_.solver_error <= options_.error_tolerance))
      throw SolverFailure("nonlinear_stiffness (" + result_.formulation + "): the estimated error of "
                          "C from the residual force, " + describe(largest_relative_force_) +
                          " (relative) x max|C_Born| / max|C| = " + describe(born_ / largest_column) +
                          " x 5/3 (the extrapolation's weights), is " + describe(result_.solver_error) +
                          ", above error_tolerance " + describe(options_.error_tolerance) +
                          (formulation_ == NonlinearFormulation::gradient_lbfgs
                               ? " (LBFGS stalls at a residual force of ~1e-7 at best; with "
                                 "non-negative stiffnesses the least-squares formulation gets further)"
                               : ""));
  }

  const NonlinearOptions& options_;
  internal::SpringSystem system_;
  NonlinearFormulation formulation_ = NonlinearFormulation::automatic;
  NonlinearResult result_;
  double stress_unit_ = 1, force_unit_ = 1, volume_ = 0, born_ = 0, stiffness_scale_ = 1;
  double largest_relative_force_ = 0, largest_correction_ = 0;
  Eigen::Index n_ = 0;
};

}  // namespace

NonlinearResult nonlinear_stiffness(const Network& network, const NonlinearOptions& options) {
  const auto start = internal::Clock::now();
  std::string invalid;
  if (!options.is_valid(&invalid)) throw InvalidInput("nonlinear_stiffness: " + invalid);
  NonlinearResult result = NonlinearRun(network, options).run();
  result.wall_seconds = internal::seconds_since(start);
  return result;
}

// What is out of range in o, and the allowed range; empty when nothing is.
static std::string problem_of(const NonlinearOptions& o) {
  if (const std::string s = internal::strain_out_of_range(o.strain); !s.empty()) return s;
  if (!(o.gradient_tolerance > 0 && o.gradient_tolerance < 1))
    return "gradient_tolerance must lie in (0, 1)";
  if (!(o.accept_tolerance >= o.gradient_tolerance && o.accept_tolerance < 1))
    return "accept_tolerance must lie in [gradient_tolerance, 1)";
  if (o.max_iterations < 1 || o.lbfgs_rank < 1) return "max_iterations and lbfgs_rank must be >= 1";
  if (!(o.error_tolerance > 0 && o.error_tolerance < 1)) return "error_tolerance must lie in (0, 1)";
  return "";
}

bool NonlinearOptions::is_valid(std::string* why) const {
  return internal::valid_unless(problem_of(*this), why);
}

}  // namespace qrl
