// The nonlinear cross-check (qrl/cross_checks.hpp): at e_J = ±ε minimise the full energy over the
// particle positions (particle 0 fixed: removes the translations) with Ceres, read the
// energy-conjugate stress P = virial·F⁻ᵀ and take central differences.
#include "solvers/nonlinear_strain.hpp"

#include <ceres/ceres.h>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "mechanics/energy.hpp"
#include "mechanics/linear_response.hpp"
#include "mechanics/spring_terms.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

Eigen::Matrix3d voigt_deformation(int J, double e) {
  static const int row[6] = {0, 1, 2, 1, 0, 0};
  static const int col[6] = {0, 1, 2, 2, 2, 1};
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  if (J < 3) {
    F(J, J) += e;
  } else {
    F(row[J], col[J]) += 0.5 * e;
    F(col[J], row[J]) += 0.5 * e;
  }
  return F;
}

Vector6d voigt_components(const Eigen::Matrix3d& m) {
  Vector6d s;
  s << m(0, 0), m(1, 1), m(2, 2), 0.5 * (m(1, 2) + m(2, 1)), 0.5 * (m(0, 2) + m(2, 0)),
      0.5 * (m(0, 1) + m(1, 0));
  return s;
}

Eigen::VectorXd affine_positions(const SpringSystem& system, const Eigen::Matrix3d& F) {
  Eigen::VectorXd x = system.positions;
  for (int p = 0; p < system.particles; ++p) x.segment<3>(3 * p) = F * x.segment<3>(3 * p);
  return x;
}

std::vector<int> load_case_columns(LoadCases cases) {
  return cases == LoadCases::paper ? std::vector<int>{0, 5} : std::vector<int>{0, 1, 2, 3, 4, 5};
}

std::vector<int> relevant_components(LoadCases cases, int J) {
  if (cases == LoadCases::all) return {0, 1, 2, 3, 4, 5};
  if (J == 0) return {0, 1, 2};
  return {J};
}

Matrix6d assemble_stiffness(LoadCases cases, const Matrix6d& columns, double* asymmetry) {
  if (asymmetry != nullptr) *asymmetry = 0;
  if (cases == LoadCases::paper)
    return cubic_tensor(columns(0, 0), 0.5 * (columns(1, 0) + columns(2, 0)), columns(5, 5));
  if (asymmetry != nullptr) *asymmetry = (columns - columns.transpose()).cwiseAbs().maxCoeff();
  return 0.5 * (columns + columns.transpose());
}

SpringSystem prepare_cross_check(const Network& network, const char* who) {
  validate(network);
  if (network.particle_count() < 2)
    throw InvalidInput(std::string(who) + ": the network has " +
                       std::to_string(network.particle_count()) +
                       " particles: the stiffness needs at least 2");
  if (network.bonds().empty())
    throw InvalidInput(std::string(who) + ": the network has no bonds");
  SpringSystem system = make_spring_system(network);
  require_stress_free(system);
  return system;
}

void require_strain(double strain, const char* who) {
  if (!(strain > 0 && strain <= 0.1))
    throw InvalidInput(std::string(who) + ": strain = " + std::to_string(strain) +
                       " is out of range: allowed is 0 < strain <= 0.1");
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The energy as a function of the non-affine displacements u of particles 1..N−1 (particle 0
// stays at its affine position), in a fixed strained box. Cost and gradient are scaled by
// `scale`.
class StrainedEnergy final : public ceres::FirstOrderFunction {
 public:
  StrainedEnergy(const SpringSystem& system, const Eigen::Matrix3d& box_matrix,
                 Eigen::VectorXd affine, double scale)
      : system_(system), box_matrix_(box_matrix), affine_(std::move(affine)), scale_(scale),
        x_(affine_), g_(affine_.size()) {}

  int NumParameters() const override { return static_cast<int>(affine_.size()) - 3; }

  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    const Eigen::Index n = affine_.size() - 3;
    x_.tail(n) = affine_.tail(n) + Eigen::Map<const Eigen::VectorXd>(u, n);
    const EnergyTerms terms = evaluate_energy(system_, box_matrix_, x_, gradient ? &g_ : nullptr);
    *cost = scale_ * terms.energy;
    if (gradient != nullptr) Eigen::Map<Eigen::VectorXd>(gradient, n) = scale_ * g_.tail(n);
    return std::isfinite(*cost);
  }

 private:
  const SpringSystem& system_;
  Eigen::Matrix3d box_matrix_;
  Eigen::VectorXd affine_;
  double scale_;
  mutable Eigen::VectorXd x_, g_;
};

void store(double* target, const Eigen::Vector3d& v) { Eigen::Map<Eigen::Vector3d>{target} = v; }

// One least-squares residual per spring: √k·(r − r0) for a bond, √k_φ·(θ − θ0) for an angle
// spring, on the displacement blocks (3 each) of the particles involved; the sum of squares over
// two is the energy evaluate_energy computes. Particle 0's block is held constant.
class BondResidual final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  BondResidual(const PeriodicBond& bond, const Eigen::Vector3d& base)
      : base_(base), rest_(bond.rest_length), root_k_(std::sqrt(bond.stiffness)) {}
  bool Evaluate(const double* const* p, double* residual, double** jacobians) const override {
    const Eigen::Vector3d a = base_ + Eigen::Map<const Eigen::Vector3d>(p[1]) -
                              Eigen::Map<const Eigen::Vector3d>(p[0]);
    residual[0] = root_k_ * (length(a) - rest_);
    if (jacobians != nullptr) {
      const Eigen::Vector3d n = root_k_ * length_gradient(a);
      if (jacobians[0] != nullptr) store(jacobians[0], -n);
      if (jacobians[1] != nullptr) store(jacobians[1], n);
    }
    return std::isfinite(residual[0]);
  }

 private:
  Eigen::Vector3d base_;  // the affine arm: F·(x_j − x_i) + B·shift
  double rest_, root_k_;
};

class AngleResidual final : public ceres::SizedCostFunction<1, 3, 3, 3> {
 public:
  AngleResidual(const PeriodicAngle& spring, const Eigen::Vector3d& base1,
                const Eigen::Vector3d& base2)
      : base1_(base1), base2_(base2), rest_(spring.rest_angle),
        root_k_(std::sqrt(spring.stiffness)) {}
  bool Evaluate(const double* const* p, double* residual, double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> uv(p[0]), u1(p[1]), u2(p[2]);
    const Eigen::Vector3d a = base1_ + u1 - uv, b = base2_ + u2 - uv;
    residual[0] = root_k_ * (angle(a, b) - rest_);
    if (jacobians != nullptr) {
      const Vector6d g = root_k_ * angle_gradient(a, b);
      if (jacobians[0] != nullptr) store(jacobians[0], -g.head<3>() - g.tail<3>());
      if (jacobians[1] != nullptr) store(jacobians[1], g.head<3>());
      if (jacobians[2] != nullptr) store(jacobians[2], g.tail<3>());
    }
    return std::isfinite(residual[0]);
  }

 private:
  Eigen::Vector3d base1_, base2_;
  double rest_, root_k_;
};

std::string describe(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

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

// LBFGS stops, whatever gradient_tolerance says, once its Wolfe line search can no longer see the
// energy decrease: the energy is a sum of ½k·(r − r0)² whose round-off (~1e-16·L·k·|r − r0| per
// spring) hides decreases below it, which leaves a residual force of about the square root of
// that noise. A restart (fresh curvature pairs, fresh line search) sometimes gets further; up to
// kRestarts of them are tried while the residual force keeps falling.
constexpr int kRestarts = 8;

Minimum minimise_lbfgs(const SpringSystem& system, const Eigen::Matrix3d& B,
                       const Eigen::VectorXd& affine, double scale, double absolute_tolerance,
                       const NonlinearOptions& options) {
  const Eigen::Index n = affine.size() - 3;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  ceres::GradientProblem problem(new StrainedEnergy(system, B, affine, scale));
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
  Minimum m;
  Eigen::VectorXd x = affine, g;
  double best = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt <= kRestarts; ++attempt) {
    ceres::GradientProblemSolver::Summary summary;
    const Eigen::VectorXd start = u;
    ceres::Solve(o, problem, u.data(), &summary);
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
    if (force <= absolute_tolerance || m.iterations >= options.max_iterations || !improved_enough)
      break;
  }
  m.x = affine;
  m.x.tail(n) += u;
  return m;
}

Minimum minimise_least_squares(const SpringSystem& system, const Eigen::Matrix3d& B,
                               const Eigen::VectorXd& affine, double absolute_tolerance,
                               const NonlinearOptions& options) {
  const Eigen::Index n3 = affine.size();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n3);
  ceres::Problem problem;
  auto block = [&u](int p) { return u.data() + 3 * p; };
  for (const PeriodicBond& bond : system.bonds)
    problem.AddResidualBlock(new BondResidual(bond, arm(affine, B, bond.i, bond.j, bond.shift)),
                             nullptr, block(bond.i), block(bond.j));
  for (const PeriodicAngle& spring : system.angles)
    problem.AddResidualBlock(
        new AngleResidual(spring, arm(affine, B, spring.vertex, spring.arm1, spring.shift1),
                          arm(affine, B, spring.vertex, spring.arm2, spring.shift2)),
        nullptr, block(spring.vertex), block(spring.arm1), block(spring.arm2));
  for (int p = 0; p < system.particles; ++p)
    if (!problem.HasParameterBlock(block(p))) problem.AddParameterBlock(block(p), 3);
  problem.SetParameterBlockConstant(block(0));
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  o.max_num_iterations = options.max_iterations;
  o.gradient_tolerance = absolute_tolerance;
  o.function_tolerance = 1e-300;
  o.parameter_tolerance = 1e-300;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  Minimum m;
  m.x = affine + u;
  m.iterations = iterations_of(summary.iterations);
  m.termination = summary.message;
  return m;
}

bool has_negative_stiffness(const SpringSystem& system) {
  for (const auto& b : system.bonds)
    if (b.stiffness < 0) return true;
  for (const auto& a : system.angles)
    if (a.stiffness < 0) return true;
  return false;
}

}  // namespace

}  // namespace qrl::internal

namespace qrl {

std::string formulation_name(NonlinearFormulation formulation) {
  return formulation == NonlinearFormulation::gradient_lbfgs
             ? "ceres GradientProblem (LBFGS)"
             : "ceres least squares (LM, sparse Cholesky)";
}

NonlinearResult nonlinear_stiffness(const Network& network, const NonlinearOptions& options) {
  using namespace internal;
  const auto start = Clock::now();
  require_strain(options.strain, "nonlinear_stiffness");
  if (!(options.gradient_tolerance > 0 && options.gradient_tolerance < 1))
    throw InvalidInput("nonlinear_stiffness: gradient_tolerance must lie in (0, 1)");
  if (!(options.accept_tolerance >= options.gradient_tolerance && options.accept_tolerance < 1))
    throw InvalidInput("nonlinear_stiffness: accept_tolerance must lie in [gradient_tolerance, 1)");
  if (options.max_iterations < 1 || options.lbfgs_rank < 1)
    throw InvalidInput("nonlinear_stiffness: max_iterations and lbfgs_rank must be >= 1");
  const SpringSystem system = prepare_cross_check(network, "nonlinear_stiffness");
  if (options.formulation == NonlinearFormulation::least_squares && has_negative_stiffness(system))
    throw InvalidInput("nonlinear_stiffness: the least-squares formulation needs non-negative "
                       "stiffnesses (residuals sqrt(k)*(r - r0)); use the LBFGS formulation");

  NonlinearResult result;
  result.formulation = formulation_name(options.formulation);
  result.measured = load_case_columns(options.load_cases);
  result.columns.setConstant(std::numeric_limits<double>::quiet_NaN());
  const double volume = network.volume();
  const double eps = options.strain;
  const Eigen::Index n = 3 * system.particles - 3;
  // The energy is divided by the median |bond stiffness| for LBFGS, so that its Hessian is O(1)
  // in the length unit and the first (steepest-descent) step has about the right length.
  std::vector<double> k;
  for (const auto& b : system.bonds) k.push_back(std::abs(b.stiffness));
  std::nth_element(k.begin(), k.begin() + static_cast<long>(k.size() / 2), k.end());
  const double stiffness_scale = k[k.size() / 2] > 0 ? k[k.size() / 2] : 1.0;

  for (int J : result.measured) {
    Vector6d stress[2];
    for (int side = 0; side < 2; ++side) {
      const auto t = Clock::now();
      NonlinearSolve solve;
      solve.voigt = J;
      solve.strain = side == 0 ? eps : -eps;
      const Eigen::Matrix3d F = voigt_deformation(J, solve.strain);
      const Eigen::Matrix3d B = F * system.box.asDiagonal();
      const Eigen::VectorXd affine = affine_positions(system, F);
      Eigen::VectorXd g;
      evaluate_energy(system, B, affine, &g);
      solve.initial_force = g.tail(n).lpNorm<Eigen::Infinity>();
      const double absolute = options.gradient_tolerance * solve.initial_force;
      Minimum m;
      if (!(solve.initial_force > 0)) {
        // No non-affine force (e.g. every site an inversion centre): the affine state is the
        // minimum already.
        m.x = affine;
        m.termination = "no non-affine force at the affine state";
      } else if (options.formulation == NonlinearFormulation::gradient_lbfgs) {
        m = minimise_lbfgs(system, B, affine, 1.0 / stiffness_scale, absolute, options);
      } else {
        m = minimise_least_squares(system, B, affine, absolute, options);
      }
      const EnergyTerms terms = evaluate_energy(system, B, m.x, &g);
      const double force = g.tail(n).lpNorm<Eigen::Infinity>();
      solve.relative_force = solve.initial_force > 0 ? force / solve.initial_force : 0.0;
      solve.iterations = m.iterations;
      solve.termination = m.termination;
      // ∂E/∂F at fixed reduced coordinates: Σ (∂E/∂arm) ⊗ (F⁻¹·arm) = virial·F⁻ᵀ.
      solve.stress = voigt_components(terms.virial * F.inverse().transpose()) / volume;
      solve.seconds = seconds_since(t);
      if (!(solve.relative_force <= options.accept_tolerance))
        throw SolverFailure("nonlinear_stiffness (" + result.formulation + "), strain e_" +
                            std::to_string(J + 1) + " = " + describe(solve.strain) +
                            ": the residual force is " + describe(solve.relative_force) +
                            " of the initial one after " + std::to_string(m.iterations) +
                            " iterations, above accept_tolerance " +
                            describe(options.accept_tolerance) + " (" + m.termination + ")");
      if (options.progress)
        options.progress("nonlinear e_" + std::to_string(J + 1) + " = " + describe(solve.strain) +
                         ": " + std::to_string(m.iterations) + " iterations, residual force " +
                         describe(solve.relative_force) + ", " + describe(solve.seconds) + " s");
      stress[side] = solve.stress;
      result.solves.push_back(solve);
    }
    result.columns.col(J) = (stress[0] - stress[1]) / (2 * eps);
  }
  result.C = assemble_stiffness(options.load_cases, result.columns, &result.asymmetry);
  result.wall_seconds = seconds_since(start);
  return result;
}

}  // namespace qrl
