// C = (B − ΞᵀH⁻¹Ξ)/V at the stress-free reference (conventions §4), with the stages timed separately
// and everything a case does not need left out.
#include <Eigen/SparseCore>
#include <algorithm>
#include <functional>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mechanics/linear_response.hpp"
#include "mechanics/spring_system.hpp"
#include "mechanics/spring_terms.hpp"
#include "network/connectivity.hpp"
#include "common/enum_names.hpp"
#include "common/interrupt.hpp"
#include "common/text.hpp"
#include "qrl/error.hpp"
#include "qrl/stiffness.hpp"
#include "linalg/block_cg.hpp"
#include "linalg/cholmod_factor.hpp"
#include "stiffness/solver_choice.hpp"
#include "stiffness/static_evidence.hpp"

namespace qrl {

namespace {

using internal::Clock;
using internal::seconds_since;
using internal::SpringSystem;

// %g: a tiny value stays visible (std::to_string would print -0.000000).
std::string general(double v) { return internal::significant(v); }

using internal::kNoRelaxation;

// A spring is strong when its Hessian weight exceeds this many times the median. Below it plain
// two-level CG converges to the promise (measured: every 10th bond ×100, N = 8: 443 iterations,
// error 1.6e-13); the paper's lattices stay below it (largest weight/median measured < 32 at
// k_dev = 0.99, < 8 at k_dev ≤ 0.67, with c_φ0 = 0, 1 and −0.11), so theirs is unchanged.
constexpr double kStrongContrast = 100.0;
// Strong groups are solved exactly only while they are islands: when one holds more than this
// share of the particles the strong springs form the lattice's skeleton themselves (e.g. angle
// springs far stiffer than the bonds, or a random tenth of the bonds percolating), which the plain
// two-level method treats like any lattice, and its exact solve would cost a fair part of a full
// factorisation. (Measured N = 8, every n-th bond stiffened: n = 10, 20 give one group of 86–100 %
// of the particles; n = 40 gives 457 groups of at most 16.)
constexpr double kMaxGroupShare = 0.25;

// The strong groups as block rows of H with particle 0 fixed (row = particle − 1).
std::vector<std::vector<int>> strong_groups(const SpringSystem& system) {
  std::vector<std::vector<int>> groups = internal::strongly_coupled_particles(system, kStrongContrast);
  for (auto& group : groups) {
    if (group.front() == 0) group.erase(group.begin());  // sorted: particle 0 can only come first
    for (int& p : group) --p;
  }
  groups.erase(std::remove_if(groups.begin(), groups.end(), [](const auto& g) { return g.size() < 2; }),
               groups.end());
  for (const auto& group : groups)
    if (static_cast<double>(group.size()) > kMaxGroupShare * system.particles) return {};
  return groups;
}

std::unique_ptr<internal::Preconditioner> make_preconditioner(const Network& network,
                                                             const SpringSystem& system,
                                                             const internal::BlockSparse3& H,
                                                             const StaticOptions& options) {
  if (options.cg_preconditioner == CgPreconditioner::block_jacobi)
    return std::make_unique<internal::BlockJacobi>(H);
  if (options.cg_preconditioner == CgPreconditioner::jacobi) return std::make_unique<internal::Jacobi>(H);
  // Particle 0 is fixed: the unknowns are particles 1 … N−1.
  const std::vector<Eigen::Vector3d> kept(network.positions().begin() + 1, network.positions().end());
  int aggregates = 0;
  // Aggregates of ~32 particles (two FCC cells) keep CG at ~25–30 iterations per strain column at
  // any size; beyond 4000 aggregates they grow instead, so that the coarse factorisation stays
  // cheap (≤ 12 000 unknowns) at the price of a few more iterations.
  const double per_aggregate = std::max(32.0, static_cast<double>(kept.size()) / 4000.0);
  std::vector<int> aggregate = internal::spatial_aggregates(kept, network.box(), per_aggregate, &aggregates);
  return std::make_unique<internal::TwoLevel>(H, std::move(aggregate), aggregates, strong_groups(system));
}

using StrainDirections = Eigen::Matrix<double, 6, Eigen::Dynamic>;

StrainDirections strain_directions(Components components) {
  if (components == Components::all) return Matrix6d::Identity();
  StrainDirections S = StrainDirections::Zero(6, 3);
  S(0, 0) = 1.0;               // ε_11
  S(1, 1) = S(2, 1) = 1.0;     // ε_22 + ε_33
  S(5, 2) = 1.0;               // ε_12 (engineering)
  return S;
}

// The probe column (internal::ProbeSequence: the same on every run, thread and rank count).
internal::MultiVector pseudo_random_column(Eigen::Index rows) {
  internal::MultiVector v(rows, 1);
  internal::ProbeSequence sequence;
  for (Eigen::Index i = 0; i < rows; ++i) v(i, 0) = sequence.next();
  return v;
}

// ---- The method's steps, in the order static_stiffness takes them ----

// The spring system the method works on, and the units it is expressed in.
struct NaturalSystem {
  SpringSystem system;
  internal::UnitScale unit;
};

// Validates the network and the options, and refuses a lattice the method does not hold for:
// stressed, under-coordinated or disconnected.
NaturalSystem prepare(const Network& network, const StaticOptions& options) {
  validate(network);
  if (network.particle_count() < 2)
    throw InvalidInput("the network has " + std::to_string(network.particle_count()) +
                       " particles: the stiffness needs at least 2");
  std::string invalid;
  if (!options.is_valid(&invalid)) throw InvalidInput("static_stiffness: " + invalid);
  // Everything below works in units near 1 (powers of two: exact), whatever the network's units.
  SpringSystem system = internal::make_spring_system(network);
  const internal::UnitScale unit = internal::natural_units(system);
  internal::rescale(system, unit);
  internal::require_stress_free(system);
  internal::require_coordination(network);
  internal::require_connected(network);
  return {std::move(system), unit};
}

// The linear response at the reference on the strains solved for.
struct LinearResponse {
  internal::StrainResponse strain;  // Ξ and B
  StrainDirections S;               // the strains solved for, as columns
  internal::MultiVector xi;         // Ξ·S with particle 0 fixed: the relaxation's right-hand sides
  double scale = 0;                 // √tr H·√tr B, the size the non-affine forces are measured against
  bool negative = false;            // some springs have negative stiffness
  bool needs_relaxation = false;
};

// B and Ξ (one pass over the springs), the strains S, Ξ·S and whether C needs relaxation at all.
LinearResponse linear_response(const SpringSystem& system, Components components, StiffnessDiagnostics& diag,
                               StiffnessTimings& time) {
  LinearResponse response;
  const auto t = Clock::now();
  response.strain = internal::assemble_strain_response(system);
  time.born = seconds_since(t);

  // The strains solved for (columns of S). Cubic: ε_11, ε_22 + ε_33 and ε_12, so that C11 = C_11,
  // C12 = (C_21 + C_31)/2 and C44 = C_66 all come from products of two solved strains
  // (variational, error quadratic in the solver's), three right-hand sides instead of six.
  response.S = strain_directions(components);
  const internal::StrainResponse& strain = response.strain;
  response.xi = (strain.xi * response.S).bottomRows(strain.xi.rows() - 3);  // particle 0 fixed
  response.strain.xi.resize(0, 6);  // Ξ itself is not needed again (N = 60: 124 MB)
  diag.xi_norm = response.xi.norm();

  response.scale =
      std::sqrt(internal::hessian_trace(system)) * std::sqrt(std::max(strain.born.trace(), 0.0));
  response.negative = internal::has_negative_stiffness(system);
  response.needs_relaxation = response.scale > 0 && diag.xi_norm > kNoRelaxation * response.scale;
  return response;
}

// The solve's state, carried from step to step; without relaxation only `relaxed` is set.
struct Relaxation : internal::RelaxationEvidence {
  using RelaxationEvidence::RelaxationEvidence;
  internal::MultiVector U, HU;  // the relaxed displacements and H·U
  std::string shortfall;        // why CG's answer was not good enough, when `auto` falls back
};

// No relaxation needed: C is the Born term.
internal::RelaxedStiffness born_term(const SpringSystem& system, const LinearResponse& response,
                                     Ordering ordering, StiffnessDiagnostics& diag, StiffnessTimings& time) {
  const StrainDirections& S = response.S;
  diag.relaxed = false;
  diag.solver = "none";
  diag.stability = Stability::construction;
  internal::RelaxedStiffness relaxed;
  relaxed.solved = S.transpose() * response.strain.born * S;
  relaxed.mixed = response.strain.born * S;
  relaxed.rounding = 4.0 * std::numeric_limits<double>::epsilon() * relaxed.solved.diagonal().cwiseAbs();
  if (response.negative) {
    // Nothing to solve, but with negative stiffnesses only a factorisation shows that the
    // lattice is stable at all.
    const auto t = Clock::now();
    const Eigen::SparseMatrix<double> H = internal::assemble_hessian_blocks(system, 0).upper();
    time.assemble = seconds_since(t);
    const internal::CholmodFactor factor(H, ordering);
    time.analyse = factor.statistics().analyse_seconds;
    time.factorize = factor.statistics().factorize_seconds;
    diag.rcond = factor.statistics().rcond;
    diag.stability = Stability::cholesky;
  }
  return relaxed;
}

// The relaxation's linear system H U = Ξ·S (particle 0 fixed) and what its solvers read.
struct Problem {
  const Network& network;
  const StaticOptions& options;
  const SpringSystem& system;
  const LinearResponse& response;
  const internal::BlockSparse3& blocks;  // H
  long unknowns;
  Eigen::VectorXd born_diagonal;  // sᵀBs for each strain s solved for
};

// sᵀBs for each strain s solved for: C's scale before relaxation.
Eigen::VectorXd born_on_strains(const LinearResponse& response) {
  const Eigen::Matrix<double, 6, Eigen::Dynamic> born_columns = response.strain.born * response.S;
  return (response.S.transpose() * born_columns).diagonal();
}

// CG's options from the user's; with sᵀBs as the offset its energy estimate measures the error of V·C.
internal::BlockCgOptions cg_options(const Problem& p, double promise) {
  internal::BlockCgOptions cg;
  cg.tolerance = p.options.cg_tolerance;
  cg.absolute_floor = std::numeric_limits<double>::epsilon() * p.response.scale;
  cg.max_iterations = p.options.cg_max_iterations;
  cg.interrupt = p.options.interrupt;
  // A quarter of the promise for CG's own estimate: the check after each round also takes the
  // residual bound, which can be the larger of the two.
  cg.energy_tolerance = 0.25 * promise;
  cg.energy_offset.assign(p.born_diagonal.data(), p.born_diagonal.data() + p.born_diagonal.size());
  return cg;
}

// The estimated ‖e_c‖²_H of each strain column of CG's answer, from the true residual rhs − HU.
void estimate_cg_error(const internal::MultiVector& rhs, const internal::MultiVector& HU,
                       const internal::Preconditioner& M, const internal::BlockCgReport& report,
                       double lambda_min, Eigen::VectorXd& solver_error) {
  // ‖e‖²_H = rᵀH⁻¹r ≤ rᵀM⁻¹r / λ_min(M⁻¹H) for the true residual r = Ξ − HU; λ_min is taken
  // as Lanczos's smallest Ritz value (an upper estimate of it, close once CG has run a few
  // dozen steps). Taken with CG's own tail estimate, which sees only the recurrence. An estimate,
  // not a bound (docs/conventions.md §6): a bound needs a lower bound of λ_min, which only a
  // factorisation gives.
  const internal::MultiVector residual = rhs - HU;
  internal::MultiVector z;
  M.apply(residual, z);
  for (Eigen::Index c = 0; c < solver_error.size(); ++c) {
    const double rz = residual.col(c).dot(z.col(c));
    const double smallest = std::min(report.ritz_min, lambda_min);
    const double bound = smallest > 0 ? rz / smallest : std::numeric_limits<double>::infinity();
    double tail = size_t(c) < report.error_energy.size() ? report.error_energy[size_t(c)]
                                                        : std::numeric_limits<double>::infinity();
    // Stagnated: the recurrence's terms are round-off and no longer extrapolate; the true
    // residual's bound then carries the estimate alone.
    if (report.stagnated && !std::isfinite(tail)) tail = 0.0;
    solver_error(c) = std::max(bound, tail);
  }
}

// The right-hand sides of CG's first round: the strain columns and one more, a pseudo-random one,
// for the smallest eigenvalue of M⁻¹H in the residual bound: the strain columns' own Krylov spaces can
// miss an isolated small eigenvalue entirely (a stiff inclusion's rigid rotation under
// contrast: measured at R = 1e8, their Ritz values and energy tail both said 1e-10 where
// the error was 9e-8). A random start has a component along every eigenvector, so its
// column cannot converge before Lanczos has found such an eigenvalue; sharing the products
// with H makes it cheap (measured N = 20: +0.1 s of 1.1 s).
// Six strains and the probe are seven columns; a zero eighth rides along (CG leaves a zero
// right-hand side idle from the start), because the product with H runs four columns per AVX2
// instruction and is faster on eight columns than on seven (N = 20: 7.1 ms against 12.5 ms).
internal::MultiVector with_probe(const internal::MultiVector& rhs) {
  const Eigen::Index m = rhs.cols();
  const Eigen::Index width = m + 1 == 7 ? 8 : m + 1;
  internal::MultiVector rhs_with_probe = internal::MultiVector::Zero(rhs.rows(), width);
  rhs_with_probe.leftCols(m) = rhs;
  rhs_with_probe.col(m) = pseudo_random_column(rhs.rows()) * rhs.norm() / std::sqrt(double(m));
  return rhs_with_probe;
}

// H's entries are rounded at ~ε of its largest eigenvalue (each a sum of up to ~100 spring terms):
// an eigenvalue of M⁻¹H below this share of the largest is zero in double precision.
constexpr double kSingularRatio = 1e3 * std::numeric_limits<double>::epsilon();
// The most steps of the probe solved alone. Lanczos finds an isolated extreme eigenvalue, such as
// a floppy mode's zero, in a few dozen steps (measured: two lattices joined by one bond, N = 3:
// ratio −2e-17 after 50 steps, where a positive definite H under contrast 1e8 stays at 1.5e-8
// after 1600).
constexpr int kProbeAloneIterations = 200;

// The probe (static_evidence.hpp) solved alone to `tolerance`, for at most kProbeAloneIterations
// steps: its report's Ritz values are Lanczos's on M⁻¹H from a start with a component along every
// eigenvector.
internal::BlockCgReport probe_alone(const Problem& p, const internal::Preconditioner& M, double tolerance) {
  internal::BlockCgOptions probe;
  probe.tolerance = tolerance;
  probe.max_iterations = kProbeAloneIterations;
  probe.interrupt = p.options.interrupt;
  internal::BlockCgReport report;
  internal::block_cg(p.blocks, M, pseudo_random_column(p.blocks.rows()), probe, &report);
  return report;
}

// With every stiffness ≥ 0 H is positive semi-definite by construction, and CG that fell short may
// have met a floppy mode: the strain columns are orthogonal to floppy modes (no spring changes
// length along one), so CG on them converges slowly rather than failing. A pseudo-random probe
// solved alone shows one: its smallest Ritz value is an upper estimate of λ_min(M⁻¹H), so a ratio
// below kSingularRatio proves H singular to double precision, as a Cholesky breakdown does.
void refuse_if_singular(const Problem& p, const internal::Preconditioner& M) {
  const internal::BlockCgReport report = probe_alone(p, M, std::numeric_limits<double>::epsilon());
  if (report.ritz_max > 0 && !(report.ritz_min > kSingularRatio * report.ritz_max))
    throw UnstableLattice("the Hessian is singular to double precision (smallest/largest eigenvalue of the "
                          "preconditioned Hessian at most " + general(report.ritz_min / report.ritz_max) +
                          "): the lattice is mechanically unstable or floppy");
}

// Preconditioned block CG in up to three rounds; sets s.shortfall where its answer falls short.
void solve_by_cg(const Problem& p, StiffnessDiagnostics& diag, StiffnessTimings& time, Relaxation& s) {
  const Eigen::Index m = p.response.S.cols();
  diag.solver = "cg";
  diag.stability = p.response.negative ? Stability::cg_curvature : Stability::construction;
  internal::BlockCgOptions cg = cg_options(p, s.promise);
  auto t = Clock::now();
  const std::unique_ptr<internal::Preconditioner> M =
      make_preconditioner(p.network, p.system, p.blocks, p.options);
  time.analyse = seconds_since(t);
  t = Clock::now();
  const internal::MultiVector& rhs = p.response.xi;
  double lambda_min = std::numeric_limits<double>::infinity();
  // CG, then the estimates of the error of its answer; while they exceed the promise and CG
  // has not stagnated, CG goes on from its answer with tolerances ten times tighter.
  constexpr int kRounds = 3;
  for (int round = 0; round < kRounds; ++round) {
    internal::BlockCgReport report;
    if (round == 0) {
      cg.lanczos_column = static_cast<int>(m);
      cg.required_columns = static_cast<int>(m);
      const internal::MultiVector both = internal::block_cg(p.blocks, *M, with_probe(rhs), cg, &report);
      s.U = both.leftCols(m);
      lambda_min = report.ritz_min;
      // Where the strain columns stopped after a few steps (a loose tolerance) the probe riding
      // along has too few Lanczos steps for its smallest Ritz value to approach λ_min: it is then
      // solved alone further (measured, --cg-tol 0.5, N = 6: 2 steps per strain, and an error
      // estimate of 1.3e-3 for an actual 2.05e-3). Both Ritz values lie above λ_min: the smaller is
      // the better estimate.
      if (report.residuals[size_t(m)] > internal::kProbeTolerance)
        lambda_min = std::min(lambda_min, probe_alone(p, *M, internal::kProbeTolerance).ritz_min);
      cg.lanczos_column = 0;
      cg.required_columns = -1;
    } else {
      s.U = internal::block_cg(p.blocks, *M, rhs, cg, &report, &s.U);
    }
    p.blocks.multiply(s.U, s.HU);
    for (Eigen::Index c = 0; c < m; ++c) diag.iterations += report.iterations[size_t(c)];  // not the probe's
    diag.rcond = report.ritz_max > 0 ? report.ritz_min / report.ritz_max
                                     : std::numeric_limits<double>::quiet_NaN();
    estimate_cg_error(rhs, s.HU, *M, report, lambda_min, s.solver_error);
    if (!report.converged) {
      s.shortfall = "conjugate gradients did not reach the tolerance " + general(cg.tolerance) +
                    " and the promised accuracy of C in " + std::to_string(diag.iterations) +
                    " iterations (summed over " + std::to_string(m) + " strains)";
      break;
    }
    s.relaxed = internal::relaxed_stiffness(p.system, p.response.S, s.U, 0);
    const double estimate = s.relative_error();
    if (estimate <= s.achievable()) break;
    if (report.stagnated) {
      s.shortfall = "conjugate gradients stagnated at an estimated relative error of C of " +
                    general(estimate) + ", above the promised " + general(s.achievable()) + " (after " +
                    std::to_string(diag.iterations) + " iterations summed over " + std::to_string(m) +
                    " strains)";
      break;
    }
    cg.tolerance *= 0.1;
    cg.energy_tolerance *= 0.1;
    if (round + 1 == kRounds)
      s.shortfall = "the estimated relative error of C from conjugate gradients, " + general(estimate) +
                    ", is above the promised " + general(s.achievable());
  }
  if (!s.shortfall.empty() && !p.response.negative) refuse_if_singular(p, *M);
  time.solve = seconds_since(t);
}

// CG fell short: `auto` falls back to CHOLMOD where the lattice is small enough for it; otherwise
// the shortfall is refused.
void fall_back_or_refuse(const StaticOptions& options, long unknowns, const std::string& shortfall,
                         StiffnessDiagnostics& diag) {
  const bool fallback =
      options.solver == LinearSolver::automatic && unknowns <= options.cholmod_fallback_max_unknowns;
  if (!fallback)
    throw SolverFailure(shortfall + (options.solver == LinearSolver::automatic
                                         ? "; the lattice is too large (" + std::to_string(unknowns) +
                                               " unknowns) for the CHOLMOD fallback (at most " +
                                               std::to_string(options.cholmod_fallback_max_unknowns) + ")"
                                         : std::string("; try --solver cholmod")) +
                        " (strong stiffness contrast or a nearly floppy lattice slows CG)");
  diag.fallback = shortfall;
}

// H⁻¹·Ξ from the factor, refined; s.solver_error holds the refinement's error estimates.
Eigen::MatrixXd refined_solve(const internal::CholmodFactor& factor, const Eigen::SparseMatrix<double>& H,
                              const Problem& p, Relaxation& s) {
  const Eigen::MatrixXd xi = p.response.xi;  // CHOLMOD's column-major form (small lattices only)
  Eigen::MatrixXd X = factor.solve(xi);
  // Iterative refinement: the correction D = H⁻¹r solves for the error itself, so rᵀD =
  // ‖e‖²_H is the error of U before the correction (an upper estimate after it). Up to four
  // steps, until that is far below the promise (one suffices unless H is very ill-conditioned).
  const double c_scale = (p.born_diagonal - (xi.transpose() * X).diagonal()).cwiseAbs().maxCoeff();
  for (int step = 0; step < 4; ++step) {
    const Eigen::MatrixXd r = xi - H.selfadjointView<Eigen::Upper>() * X;
    const Eigen::MatrixXd D = factor.solve(r);
    for (Eigen::Index c = 0; c < s.solver_error.size(); ++c)
      s.solver_error(c) = std::abs(r.col(c).dot(D.col(c)));
    X += D;
    if (s.solver_error.maxCoeff() <= 1e-3 * s.promise * c_scale) break;
  }
  return X;
}

// Sparse Cholesky (which also proves H positive definite), iterative refinement and the check of
// the estimated error against what is achievable.
void solve_by_cholmod(const Problem& p, StiffnessDiagnostics& diag, StiffnessTimings& time, Relaxation& s) {
  diag.solver = "cholmod";
  diag.stability = Stability::cholesky;
  auto t = Clock::now();
  const Eigen::SparseMatrix<double> H = p.blocks.upper();
  time.assemble += seconds_since(t);
  internal::CholmodFactor factor(H, p.options.ordering);
  const auto& stats = factor.statistics();
  time.analyse += stats.analyse_seconds;
  time.factorize = stats.factorize_seconds;
  diag.rcond = stats.rcond;
  diag.factor_nonzeros = static_cast<long>(stats.factor_nonzeros);
  diag.factor_flops = stats.flops;
  t = Clock::now();
  s.U = refined_solve(factor, H, p, s);
  p.blocks.multiply(s.U, s.HU);
  time.solve = seconds_since(t);
  s.relaxed = internal::relaxed_stiffness(p.system, p.response.S, s.U, 0);
  const double estimate = s.relative_error();
  if (!(estimate <= s.achievable()))
    throw SolverFailure("the estimated relative error of C after CHOLMOD and iterative refinement, " +
                        general(estimate) + ", is above the promised " + general(s.achievable()) +
                        ": H is too ill-conditioned for double precision (rcond " + general(stats.rcond) +
                        ")");
}

// The relaxation H U = Ξ·S by the chosen solver (CG, falling back to CHOLMOD where `auto` allows).
// Where a solver fails and the springs' contrast leaves H too ill-conditioned for double
// precision, the refusal names the conditioning (exit 4): a stalled CG or a Cholesky breakdown is
// then double precision's limit, not the lattice's. Every stiffness ≥ 0 makes H positive
// semi-definite by construction, so a breakdown under a contrast double can take is a floppy mode.
void relax(const Network& network, const StaticOptions& options, const SpringSystem& system,
           const LinearResponse& response, StiffnessDiagnostics& diag, StiffnessTimings& time, Relaxation& relaxation) {
  const auto t = Clock::now();
  // Particle 0 fixed: removes the three translations.
  const internal::BlockSparse3 blocks = internal::assemble_hessian_blocks(system, 0);
  time.assemble = seconds_since(t);
  internal::throw_if_interrupted(options.interrupt, "static stiffness");
  diag.hessian_nonzeros = 9 * blocks.blocks();
  const long unknowns = static_cast<long>(blocks.rows());
  LinearSolver solver = internal::chosen_solver(options, unknowns, response.negative);
  const Problem problem{network, options, system, response, blocks, unknowns, born_on_strains(response)};
  try {
    if (solver == LinearSolver::cg) {
      solve_by_cg(problem, diag, time, relaxation);
      if (!relaxation.shortfall.empty()) {
        fall_back_or_refuse(options, unknowns, relaxation.shortfall, diag);
        solver = LinearSolver::cholmod;
      }
    }
    if (solver == LinearSolver::cholmod) {
      internal::throw_if_interrupted(options.interrupt, "static stiffness");
      solve_by_cholmod(problem, diag, time, relaxation);
    }
  } catch (const UnstableLattice&) {
    if (!response.negative)
      internal::require_conditioning_within({internal::stiffness_contrast(system)}, relaxation.promise);
    throw;
  } catch (const SolverFailure&) {
    internal::require_conditioning_within({internal::stiffness_contrast(system)}, relaxation.promise);
    throw;
  }
  diag.residual = (relaxation.HU - response.xi).norm() / diag.xi_norm;
  relaxation.promise_met = relaxation.achievable();
}

}  // namespace

// The method: the linear response (H, Ξ, B) at the stress-free reference, the relaxation solve
// H U = Ξ·S (none where Ξ vanishes), then C = (B − ΞᵀH⁻¹Ξ)/V with its diagnostics.
StiffnessResult static_stiffness(const Network& network, const StaticOptions& options) {
  if (options.solver == LinearSolver::petsc)
    throw InvalidInput("solver petsc solves a quasi-random lattice across MPI ranks (qrl-stiffness "
                       "without --network, run_ensemble); a given network is solved with auto, cholmod or cg");
  const auto start = Clock::now();
  const auto interrupted = [&options] { internal::throw_if_interrupted(options.interrupt, "static stiffness"); };
  const NaturalSystem natural = prepare(network, options);
  interrupted();
  const SpringSystem& system = natural.system;

  StiffnessResult result;
  StiffnessDiagnostics& diag = result.diagnostics;
  StiffnessTimings& time = result.timings;
  const LinearResponse response = linear_response(system, options.components, diag, time);
  interrupted();
  Relaxation relaxation(response.S.cols(), promised_relative_error(options));
  if (!response.needs_relaxation) {
    relaxation.relaxed = born_term(system, response, options.ordering, diag, time);
  } else {
    relax(network, options, system, response, diag, time, relaxation);
  }
  const internal::StiffnessContrast contrast{diag.relaxed ? internal::stiffness_contrast(system) : 0.0};
  internal::stiffness_with_diagnostics(contrast, natural.unit, system.box.prod(), options.components, relaxation,
                                       result);
  time.total = seconds_since(start);
  return result;
}

Moduli analyze(const StiffnessResult& result) {
  return result.complete ? analyze(result.C) : analyze_paper(result.paper);
}

namespace {

using internal::name_of;
using internal::value_of;

const std::pair<Components, const char*> kComponents[] = {{Components::all, "all"}, {Components::cubic, "cubic"}};
const std::pair<LinearSolver, const char*> kSolvers[] = {
    {LinearSolver::automatic, "auto"}, {LinearSolver::cholmod, "cholmod"}, {LinearSolver::cg, "cg"},
    {LinearSolver::petsc, "petsc"}};
const std::pair<CgPreconditioner, const char*> kPreconditioners[] = {{CgPreconditioner::two_level, "two-level"},
                                                                     {CgPreconditioner::block_jacobi, "block-jacobi"},
                                                                     {CgPreconditioner::jacobi, "jacobi"}};
const std::pair<Ordering, const char*> kOrderings[] = {{Ordering::metis, "metis"}, {Ordering::amd, "amd"}};
const std::pair<Stability, const char*> kStabilities[] = {{Stability::cholesky, "cholesky"},
                                                           {Stability::construction, "construction"},
                                                           {Stability::cg_curvature, "cg-curvature"},
                                                           {Stability::not_examined, ""}};

}  // namespace

const char* to_string(Components value) { return name_of(kComponents, value); }
const char* to_string(LinearSolver value) { return name_of(kSolvers, value); }
const char* to_string(CgPreconditioner value) { return name_of(kPreconditioners, value); }
const char* to_string(Ordering value) { return name_of(kOrderings, value); }
const char* to_string(Stability value) { return name_of(kStabilities, value); }
bool from_string(const std::string& text, Components* value) { return value_of(kComponents, text, value); }
bool from_string(const std::string& text, LinearSolver* value) { return value_of(kSolvers, text, value); }
bool from_string(const std::string& text, CgPreconditioner* value) {
  return value_of(kPreconditioners, text, value);
}
bool from_string(const std::string& text, Ordering* value) { return value_of(kOrderings, text, value); }
bool from_string(const std::string& text, Stability* value) { return value_of(kStabilities, text, value); }
template <>
std::vector<std::string> names_of<Components>() { return internal::names_in(kComponents); }
template <>
std::vector<std::string> names_of<LinearSolver>() { return internal::names_in(kSolvers); }
template <>
std::vector<std::string> names_of<CgPreconditioner>() { return internal::names_in(kPreconditioners); }
template <>
std::vector<std::string> names_of<Ordering>() { return internal::names_in(kOrderings); }

bool StaticOptions::is_valid(std::string* why) const {
  auto refuse = [&](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (!(cg_tolerance > 0 && cg_tolerance < 1))
    return refuse("cg_tolerance = " + general(cg_tolerance) + " is out of range: allowed is 0 < cg_tolerance < 1");
  if (cg_max_iterations < 1)
    return refuse("cg_max_iterations = " + std::to_string(cg_max_iterations) + " is out of range: allowed is >= 1");
  if (cg_min_unknowns < 0 || cholmod_max_unknowns_negative < 0 || cholmod_fallback_max_unknowns < 0)
    return refuse("cg_min_unknowns, cholmod_max_unknowns_negative and cholmod_fallback_max_unknowns must be >= 0");
  return true;
}

double promised_relative_error(const StaticOptions& options) {
  return 100.0 * options.cg_tolerance * options.cg_tolerance;
}

}  // namespace qrl
