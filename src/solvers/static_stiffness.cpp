// C = (B − ΞᵀH⁻¹Ξ)/V at the stress-free reference (SPEC §4), with the stages timed separately
// and everything a case does not need left out.
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mechanics/linear_response.hpp"
#include "mechanics/spring_system.hpp"
#include "mechanics/spring_terms.hpp"
#include "qrl/error.hpp"
#include "qrl/stiffness.hpp"
#include "solvers/block_cg.hpp"
#include "solvers/cholmod_factor.hpp"

namespace qrl {

namespace {

using Clock = std::chrono::steady_clock;
using internal::SpringSystem;

// %g: a tiny value stays visible (std::to_string would print -0.000000).
std::string general(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Below this relative size of the non-affine forces the lattice needs no relaxation: on a lattice
// whose every site is an inversion centre Ξ is exactly zero and only round-off (~1e-16 of the
// scale) remains; the relaxation term is then O(ρ²) of the Born term, far below double precision.
constexpr double kNoRelaxation = 1e-10;

// Σ |k|·|∂q/∂u|² over the springs: the trace of H with |k|, the scale Ξ is measured against
// (each spring's k·g_u⊗g_ε is bounded by this and the Born term's trace, by Cauchy–Schwarz).
double hessian_scale(const SpringSystem& system) {
  double trace = 0.0;
  for (const auto& b : system.bonds) trace += 2.0 * std::abs(b.stiffness);
  const Eigen::Matrix3d box = system.box.asDiagonal();
  for (const auto& a : system.angles) {
    const Eigen::Vector3d r1 = internal::arm(system.positions, box, a.vertex, a.arm1, a.shift1);
    const Eigen::Vector3d r2 = internal::arm(system.positions, box, a.vertex, a.arm2, a.shift2);
    const internal::Vector6d g = internal::angle_gradient(r1, r2);
    const Eigen::Vector3d g1 = g.head<3>(), g2 = g.tail<3>();
    trace += std::abs(a.stiffness) * (g1.squaredNorm() + g2.squaredNorm() + (g1 + g2).squaredNorm());
  }
  return trace;
}

// A particle that fewer than three springs (bonds or angle springs) touch has a zero-energy mode
// whatever the stiffnesses: each spring adds one direction k·g⊗g to its 3×3 block, so moving it
// normal to those ≤ 2 directions, all else fixed, costs nothing. Floppy, whatever a solver says.
void require_coordination(const Network& network) {
  std::vector<int> count(static_cast<size_t>(network.particle_count()), 0);
  for (const auto& b : network.bonds()) {
    ++count[static_cast<size_t>(b.i)];
    ++count[static_cast<size_t>(b.j)];
  }
  for (const auto& a : network.angles()) {
    ++count[static_cast<size_t>(a.vertex)];
    ++count[static_cast<size_t>(a.arm1)];
    ++count[static_cast<size_t>(a.arm2)];
  }
  const long floppy = std::count_if(count.begin(), count.end(), [](int c) { return c < 3; });
  if (floppy > 0) {
    const int min_count = *std::min_element(count.begin(), count.end());
    throw UnstableLattice(std::to_string(floppy) + " of " + std::to_string(count.size()) +
                          " particles are held by fewer than 3 springs (the fewest: " +
                          std::to_string(min_count) +
                          "), so the lattice is floppy: each can move normal to its springs at no "
                          "energy cost. Raise the cutoff a_cut or lower k_dev.");
  }
}

bool has_negative_stiffness(const SpringSystem& system) {
  for (const auto& b : system.bonds)
    if (b.stiffness < 0) return true;
  for (const auto& a : system.angles)
    if (a.stiffness < 0) return true;
  return false;
}

std::unique_ptr<internal::Preconditioner> make_preconditioner(const Network& network,
                                                             const internal::BlockSparse3& H,
                                                             const StaticOptions& options) {
  if (options.cg_preconditioner == "block-jacobi")
    return std::make_unique<internal::BlockJacobi>(H);
  if (options.cg_preconditioner == "jacobi") return std::make_unique<internal::Jacobi>(H);
  if (options.cg_preconditioner != "two-level")
    throw InvalidInput("cg_preconditioner = '" + options.cg_preconditioner +
                       "' is not known: allowed are two-level, block-jacobi, jacobi");
  // Particle 0 is fixed: the unknowns are particles 1 … N−1.
  const std::vector<Eigen::Vector3d> kept(network.positions().begin() + 1, network.positions().end());
  int aggregates = 0;
  // Aggregates of ~32 particles (two FCC cells) keep CG at ~25–30 iterations per strain column at
  // any size; beyond 4000 aggregates they grow instead, so that the coarse factorisation stays
  // cheap (≤ 12 000 unknowns) at the price of a few more iterations.
  const double per_aggregate = std::max(32.0, static_cast<double>(kept.size()) / 4000.0);
  std::vector<int> aggregate = internal::spatial_aggregates(kept, network.box(), per_aggregate, &aggregates);
  return std::make_unique<internal::TwoLevel>(H, std::move(aggregate), aggregates);
}

}  // namespace

StiffnessResult static_stiffness(const Network& network, const StaticOptions& options) {
  const auto start = Clock::now();
  validate(network);
  if (network.particle_count() < 2)
    throw InvalidInput("the network has " + std::to_string(network.particle_count()) +
                       " particles: the stiffness needs at least 2");
  if (!(options.cg_tolerance > 0 && options.cg_tolerance < 1))
    throw InvalidInput("cg_tolerance must lie in (0, 1)");
  const SpringSystem system = internal::make_spring_system(network);
  internal::require_stress_free(system);
  require_coordination(network);

  StiffnessResult result;
  StiffnessDiagnostics& diag = result.diagnostics;
  StiffnessTimings& time = result.timings;
  const double volume = network.volume();

  auto t = Clock::now();
  const internal::StrainResponse strain = internal::assemble_strain_response(system);
  time.born = seconds_since(t);

  const std::vector<int> columns =
      options.components == Components::all ? std::vector<int>{0, 1, 2, 3, 4, 5}
                                            : std::vector<int>{0, 5};
  Eigen::MatrixXd xi(strain.xi.rows() - 3, static_cast<Eigen::Index>(columns.size()));
  for (size_t c = 0; c < columns.size(); ++c)
    xi.col(static_cast<Eigen::Index>(c)) = strain.xi.col(columns[c]).tail(xi.rows());
  diag.xi_norm = xi.norm();

  const double scale = std::sqrt(hessian_scale(system) * std::max(strain.born.trace(), 0.0));
  Eigen::MatrixXd relaxation = Eigen::MatrixXd::Zero(6, static_cast<Eigen::Index>(columns.size()));

  const bool negative = has_negative_stiffness(system);
  const bool needs_relaxation = scale > 0 && diag.xi_norm > kNoRelaxation * scale;
  if (!needs_relaxation) {
    diag.relaxed = false;
    diag.solver = "none";
    diag.stability = "construction";
    if (negative) {
      // Nothing to solve, but with negative stiffnesses only a factorisation shows that the
      // lattice is stable at all.
      t = Clock::now();
      const Eigen::SparseMatrix<double> H = internal::assemble_hessian_blocks(system, 0).upper();
      time.assemble = seconds_since(t);
      const internal::CholmodFactor factor(H, options.ordering);
      time.analyse = factor.statistics().analyse_seconds;
      time.factorize = factor.statistics().factorize_seconds;
      diag.rcond = factor.statistics().rcond;
      diag.stability = "cholesky";
    }
  } else {
    t = Clock::now();
    // Particle 0 fixed: removes the three translations.
    const internal::BlockSparse3 blocks = internal::assemble_hessian_blocks(system, 0);
    time.assemble = seconds_since(t);
    diag.hessian_nonzeros = 9 * blocks.blocks();

    LinearSolver solver = options.solver;
    if (solver == LinearSolver::automatic) {
      const long unknowns = static_cast<long>(blocks.rows());
      const bool small = unknowns < options.cg_min_unknowns;
      const bool prove = negative && unknowns <= options.cholmod_max_unknowns_negative;
      solver = (small || prove) ? LinearSolver::cholmod : LinearSolver::cg;
    }

    Eigen::MatrixXd U, HU;
    if (solver == LinearSolver::cholmod) {
      diag.solver = "cholmod";
      diag.stability = "cholesky";
      t = Clock::now();
      const Eigen::SparseMatrix<double> H = blocks.upper();
      time.assemble += seconds_since(t);
      internal::CholmodFactor factor(H, options.ordering);
      const auto& s = factor.statistics();
      time.analyse = s.analyse_seconds;
      time.factorize = s.factorize_seconds;
      diag.rcond = s.rcond;
      diag.factor_nonzeros = static_cast<long>(s.factor_nonzeros);
      diag.factor_flops = s.flops;
      t = Clock::now();
      U = factor.solve(xi);
      HU = H.selfadjointView<Eigen::Upper>() * U;
      time.solve = seconds_since(t);
    } else {
      diag.solver = "cg";
      diag.stability = negative ? "cg-curvature" : "construction";
      internal::BlockCgOptions cg;
      cg.tolerance = options.cg_tolerance;
      cg.absolute_floor = std::numeric_limits<double>::epsilon() * scale;
      cg.max_iterations = options.cg_max_iterations;
      internal::BlockCgReport report;
      t = Clock::now();
      const std::unique_ptr<internal::Preconditioner> M = make_preconditioner(network, blocks, options);
      time.analyse = seconds_since(t);
      t = Clock::now();
      const internal::MultiVector rhs = xi;
      const internal::MultiVector solution = internal::block_cg(blocks, *M, rhs, cg, &report);
      internal::MultiVector product;
      blocks.multiply(solution, product);
      U = solution;
      HU = product;
      time.solve = seconds_since(t);
      for (int i : report.iterations) diag.iterations += i;
      diag.rcond = report.ritz_max > 0 ? report.ritz_min / report.ritz_max
                                       : std::numeric_limits<double>::quiet_NaN();
      if (!report.converged)
        throw SolverFailure("conjugate gradients did not reach the tolerance " +
                            general(options.cg_tolerance) + " in " +
                            std::to_string(options.cg_max_iterations) +
                            " iterations: the lattice may be nearly floppy; try --solver cholmod");
    }
    diag.residual = (HU - xi).norm() / diag.xi_norm;
    // Column b of ΞᵀH⁻¹Ξ is Ξᵀ·U_b. Between solved strains use 2ΞᵀU − Uᵀ(HU) instead: it equals
    // the same with an error quadratic in the error of U (the relaxation energy is stationary at
    // the exact U), where ΞᵀU alone is linear in it.
    const Eigen::MatrixXd xi_all = strain.xi.bottomRows(xi.rows());
    relaxation = xi_all.transpose() * U;
    const Eigen::MatrixXd variational = 2.0 * xi.transpose() * U - U.transpose() * HU;
    for (size_t a = 0; a < columns.size(); ++a)
      for (size_t b = 0; b < columns.size(); ++b)
        relaxation(columns[a], static_cast<Eigen::Index>(b)) =
            variational(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
  }

  t = Clock::now();
  Matrix6d C;
  if (options.components == Components::all) {
    C = (strain.born - relaxation) / volume;
  } else {
    // Columns ε_11 and ε_12 (engineering): C11 = C_11, C12 = mean(C_21, C_31), C44 = C_66.
    const Eigen::VectorXd c1 = (strain.born.col(0) - relaxation.col(0)) / volume;
    const Eigen::VectorXd c6 = (strain.born.col(5) - relaxation.col(1)) / volume;
    const double C11 = c1(0), C12 = 0.5 * (c1(1) + c1(2)), C44 = c6(5);
    C.setZero();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) C(i, j) = (i == j) ? C11 : C12;
      C(i + 3, i + 3) = C44;
    }
  }
  diag.asymmetry = (C - C.transpose()).cwiseAbs().maxCoeff();
  result.C = 0.5 * (C + C.transpose());
  diag.min_eigenvalue_C = Eigen::SelfAdjointEigenSolver<Matrix6d>(result.C).eigenvalues()(0);
  time.born += seconds_since(t);
  if (!(diag.min_eigenvalue_C > 0))
    throw UnstableLattice("the stiffness C is not positive definite (smallest eigenvalue " +
                          general(diag.min_eigenvalue_C) +
                          "): the lattice is mechanically unstable");
  time.total = seconds_since(start);
  return result;
}

}  // namespace qrl
