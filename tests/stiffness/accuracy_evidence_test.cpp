// Evidence of accuracy (issue 11 §1): every static result carries an estimate of its own error,
// and a result whose estimate misses the promise (100·cg_tol²) is improved or refused — never
// returned. Checked off the paper's path, where the old code returned wrong numbers with exit 0:
// stiffness contrast (random subsets and a stiff inclusion), units far from 1, disconnected parts.
//
// Reference. extended_precision_stiffness (long double, dense Cholesky, assembled independently);
// its spring-sum form, which does not cancel B against ΞᵀH⁻¹Ξ. Its own error: the long-double
// analogue of ours, (4·ε_LD·R)² from assembling H plus the Cholesky's, far below the promise for
// R ≤ 1e8 (ε_LD = 5.4e-20); the comparisons allow promise + 10·ε_LD·R to be safe.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "network/network_transform.hpp"
#include "studies/extended_precision.hpp"

namespace {

constexpr double kLongDoubleEpsilon = 5.4e-20;

qrl::Network quasi_random(int cells) {
  qrl::QrlParameters p;
  p.cells = cells;
  p.kdev = 0.67;
  p.L_min = p.a_cut;
  return qrl::make_quasi_random_network(p, 0);
}

qrl::Network every_tenth(const qrl::Network& net, double R) {
  return qrl::internal::with_every_nth_bond_stiffened(net, R, 10);
}

qrl::Network inclusion(const qrl::Network& net, double R) { return qrl::internal::with_stiff_inclusion(net, R, 0.25); }

using qrl::relative_difference;

qrl::StaticOptions with_solver(qrl::LinearSolver solver) {
  qrl::StaticOptions o;
  o.solver = solver;
  o.cg_min_unknowns = 0;  // `automatic` starts with CG even on these small lattices
  return o;
}

struct Outcome {
  bool accepted = false;
  qrl::StiffnessResult result;
  std::string message;
};

Outcome solve(const qrl::Network& net, qrl::LinearSolver solver) {
  Outcome o;
  try {
    o.result = qrl::static_stiffness(net, with_solver(solver));
    o.accepted = true;
  } catch (const qrl::SolverFailure& e) {
    o.message = e.what();
  }
  return o;
}

enum class Stiffened { every_tenth_bond, every_fortieth_bond, inclusion };

struct ContrastCase {
  const char* name;
  double R;
  Stiffened which;
};

// Every 10th bond stiffened percolates (one strong group of nearly every particle); every 40th
// and the inclusion leave islands of strong springs, which the two-level preconditioner solves
// exactly (static_stiffness.cpp), so CG alone must meet the promise there at any contrast.
bool islands(Stiffened which) { return which != Stiffened::every_tenth_bond; }

qrl::Network stiffened(const qrl::Network& base, const ContrastCase& c) {
  switch (c.which) {
    case Stiffened::every_tenth_bond: return every_tenth(base, c.R);
    case Stiffened::every_fortieth_bond: return qrl::internal::with_every_nth_bond_stiffened(base, c.R, 40);
    case Stiffened::inclusion: return inclusion(base, c.R);
  }
  return base;
}

// Printed by name in test listings (gtest would print the struct's bytes).
void PrintTo(const ContrastCase& c, std::ostream* os) { *os << c.name << " (R = " << c.R << ")"; }

class Contrast : public ::testing::TestWithParam<ContrastCase> {};

// Accepted ⇒ accurate to the promise (with its evidence below the promise); refused ⇒ the
// message names the estimate. CHOLMOD and `automatic` (CG, then the CHOLMOD fallback) must give
// an answer up to R = 1e8; at 1e12 assembling H in double loses (4ε·R)² ≈ 8e-7 > 1e-10 of C, and
// every solver refuses.
TEST_P(Contrast, AcceptedResultsMeetThePromiseAndTheRestAreRefused) {
  const ContrastCase c = GetParam();
  const qrl::Network base = quasi_random(4);
  const qrl::Network net = stiffened(base, c);
  const auto reference = qrl::internal::extended_precision_stiffness(net);
  ASSERT_TRUE(reference.positive_definite);
  const double promise = qrl::promised_relative_error(qrl::StaticOptions{});
  const double allowed = promise + 10 * kLongDoubleEpsilon * c.R;
  for (auto solver : {qrl::LinearSolver::cholmod, qrl::LinearSolver::cg, qrl::LinearSolver::automatic}) {
    SCOPED_TRACE(static_cast<int>(solver));
    const Outcome o = solve(net, solver);
    if (o.accepted) {
      const auto& d = o.result.diagnostics;
      EXPECT_LE(d.solver_error, promise);
      EXPECT_LE(d.error_estimate, promise);
      EXPECT_LE(relative_difference(o.result.C, reference.C_spring_sum), allowed) << "solver " << d.solver;
    } else {
      EXPECT_NE(o.message.find("above the promised"), std::string::npos) << o.message;
    }
    if (c.R <= 1e8 && (solver != qrl::LinearSolver::cg || islands(c.which))) {
      EXPECT_TRUE(o.accepted) << o.message;
    }
    if (c.R >= 1e12) {
      EXPECT_FALSE(o.accepted);
    }
    if (c.R <= 1e2) {
      EXPECT_TRUE(o.accepted) << o.message;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Static, Contrast,
    ::testing::Values(ContrastCase{"tenth_1e2", 1e2, Stiffened::every_tenth_bond},
                      ContrastCase{"tenth_1e4", 1e4, Stiffened::every_tenth_bond},
                      ContrastCase{"tenth_1e6", 1e6, Stiffened::every_tenth_bond},
                      ContrastCase{"tenth_1e8", 1e8, Stiffened::every_tenth_bond},
                      ContrastCase{"tenth_1e12", 1e12, Stiffened::every_tenth_bond},
                      // Issue 25: H positive definite but beyond double precision (CHOLMOD broke
                      // down and said "unstable or floppy", exit 3): refused as a solver limit.
                      ContrastCase{"tenth_1e16", 1e16, Stiffened::every_tenth_bond},
                      ContrastCase{"fortieth_1e4", 1e4, Stiffened::every_fortieth_bond},
                      ContrastCase{"fortieth_1e8", 1e8, Stiffened::every_fortieth_bond},
                      ContrastCase{"inclusion_1e4", 1e4, Stiffened::inclusion},
                      ContrastCase{"inclusion_1e8", 1e8, Stiffened::inclusion},
                      ContrastCase{"inclusion_1e12", 1e12, Stiffened::inclusion}),
    [](const auto& info) { return std::string(info.param.name); });

// The preconditioner follows the strong springs: on islands of strong springs CG's iteration
// count does not grow with the contrast. Measured N = 6: without contrast (R = 1) 143
// iterations; an inclusion 119 at every R = 1e2 … 1e8; every 40th bond 182–184 at R = 1e4 … 1e8
// (plain two-level stagnated from R = 1e4 on both). Asserted: within 1.5× the contrast-free count
// (the stiff islands change the spectrum's shape, not its spread: +29 % measured), and from
// R = 1e4 to 1e8 — four decades of contrast — within 10 % of the count at 1e4.
TEST(Preconditioner, IterationsOnStrongIslandsDoNotGrowWithContrast) {
  const qrl::Network base = quasi_random(6);
  const long uniform = qrl::static_stiffness(base, with_solver(qrl::LinearSolver::cg)).diagnostics.iterations;
  for (Stiffened which : {Stiffened::inclusion, Stiffened::every_fortieth_bond}) {
    SCOPED_TRACE(static_cast<int>(which));
    long at_1e4 = 0;
    for (double R : {1e4, 1e6, 1e8}) {
      SCOPED_TRACE(R);
      const auto r = qrl::static_stiffness(stiffened(base, ContrastCase{"", R, which}),
                                           with_solver(qrl::LinearSolver::cg));
      EXPECT_EQ(r.diagnostics.solver, "cg");
      if (R == 1e4) at_1e4 = r.diagnostics.iterations;
      EXPECT_LE(r.diagnostics.iterations, 1.5 * uniform);
      EXPECT_LE(r.diagnostics.iterations, 1.1 * at_1e4);
    }
  }
}

// The largest |C_ij − exact_ij| over the entries C measured (cubic: C_11 and C_66; the others
// NaN), relative to max|exact_ij|: the measure of error_estimate.
double measured_error(const qrl::Matrix6d& C, const qrl::Matrix6d& exact) {
  double error = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      if (!std::isnan(C(i, j))) error = std::max(error, std::abs(C(i, j) - exact(i, j)));
  return error / exact.cwiseAbs().maxCoeff();
}

// The error estimate is above the actual error over a grid of tolerances (from 0.5, where CG
// stops after one or two steps per strain, to 1e-6), sizes, components and solvers, and the error
// is inside the promise (the tolerance is tightened when the first answer misses it). Before the
// probe was solved on alone at loose tolerances, its few Lanczos steps put the smallest Ritz value
// far above λ_min and the estimate below the error (N = 4, cg_tolerance 0.5: 1.7e-3 against 2.4e-3).
// Reference: long double (its error ≤ 10·ε_LD, file header), the only allowance.
TEST(ErrorEstimate, IsAboveTheActualErrorOverAGrid) {
  for (int cells : {3, 4}) {
    const qrl::Network net = quasi_random(cells);
    const qrl::Matrix6d exact = qrl::internal::extended_precision_stiffness(net).C_spring_sum;
    for (auto solver : {qrl::LinearSolver::cg, qrl::LinearSolver::cholmod})
      for (auto components : {qrl::Components::all, qrl::Components::cubic})
        for (double tol : {0.5, 0.1, 1e-2, 1e-3, 1e-4, 1e-6}) {
          SCOPED_TRACE(::testing::Message() << "N = " << cells << ", " << qrl::to_string(solver) << ", "
                                            << qrl::to_string(components) << ", tol " << tol);
          qrl::StaticOptions o = with_solver(solver);
          o.components = components;
          o.cg_tolerance = tol;
          const auto r = qrl::static_stiffness(net, o);
          EXPECT_LE(measured_error(r.C, exact), r.diagnostics.error_estimate + 10 * kLongDoubleEpsilon);
          EXPECT_LE(r.diagnostics.solver_error, qrl::promised_relative_error(o));
          EXPECT_GT(r.diagnostics.error_estimate, 0.0);
        }
  }
}

// The old form B − (2ΞᵀU − UᵀHU) lost the digits of B/C under contrast even with CHOLMOD
// (R = 1e12: max|C − Cᵀ| 3e-4). The spring-energy form is symmetric and its round-off estimate
// stays near ε.
TEST(ErrorEstimate, SpringSumHasNoCancellationUnderContrast) {
  const qrl::Network net = every_tenth(quasi_random(4), 1e8);
  const auto r = qrl::static_stiffness(net, with_solver(qrl::LinearSolver::cholmod));
  EXPECT_EQ(r.diagnostics.asymmetry, 0.0);
  EXPECT_LT(r.diagnostics.rounding_error, 1e-12);
}

// Units: powers of two scale C exactly (the numerics run in power-of-two units of the network);
// any scale inside the double range, even 1e±160 in length, gives C to round-off.
TEST(Units, PowersOfTwoScaleBitForBitAndFarScalesToRoundOff) {
  const qrl::Network net = quasi_random(3);
  const qrl::Matrix6d C = qrl::static_stiffness(net).C;
  const double two = std::ldexp(1.0, 300);
  const qrl::Matrix6d C2 = qrl::static_stiffness(qrl::internal::scaled_network(net, 1.0 / two, two)).C;
  EXPECT_EQ((C2 - C * two * two).cwiseAbs().maxCoeff(), 0.0);
  for (auto [length, stiffness] : {std::pair{1e160, 1.0}, std::pair{1e-160, 1.0}, std::pair{1.0, 1e155},
                                   std::pair{1.0, 1e-200}, std::pair{1e-150, 1e150}}) {
    SCOPED_TRACE(std::to_string(length) + " " + std::to_string(stiffness));
    const auto r = qrl::static_stiffness(qrl::internal::scaled_network(net, length, stiffness));
    EXPECT_TRUE(r.diagnostics.relaxed);
    // C scales as stiffness/length; the scaled inputs themselves are rounded (≈ 1 ulp each).
    EXPECT_LT(relative_difference(r.C / (stiffness / length), C), 1e-13);
    const qrl::Moduli m = qrl::analyze(r.C);
    EXPECT_TRUE(std::isfinite(m.E) && std::isfinite(m.K_R) && std::isfinite(m.E_H));
  }
}

TEST(Units, ModuliAndStatisticsNeitherOverflowNorUnderflow) {
  const qrl::Matrix6d C = qrl::static_stiffness(quasi_random(3)).C;
  const qrl::Moduli m = qrl::analyze(C);
  for (double s : {std::ldexp(1.0, 1000), std::ldexp(1.0, -1000)}) {
    const qrl::Moduli ms = qrl::analyze(C * s);
    EXPECT_EQ(ms.E, m.E * s);
    EXPECT_EQ(ms.nu, m.nu);
    EXPECT_EQ(ms.A_U, m.A_U);
    const qrl::Statistic st = qrl::summarize({m.E * s, 1.5 * m.E * s, 2 * m.E * s});
    const qrl::Statistic s1 = qrl::summarize({m.E, 1.5 * m.E, 2 * m.E});
    EXPECT_EQ(st.std, s1.std * s);
  }
}

// Two interpenetrating copies of a lattice with no spring between them, `shift` apart.
qrl::Network two_copies(const qrl::Network& one, const Eigen::Vector3d& shift) {
  qrl::Network two(one.box());
  const int n = one.particle_count();
  for (const auto& x : one.positions()) two.add_particle(x);
  for (const auto& x : one.positions()) two.add_particle(x + shift);
  for (const auto& b : one.bonds()) {
    two.add_bond(b.i, b.j, b.rest_length, b.stiffness);
    two.add_bond(b.i + n, b.j + n, b.rest_length, b.stiffness);
  }
  return two;
}

const Eigen::Vector3d kShift(0.31, 0.17, 0.23);

// Each copy can translate against the other at no energy cost. CHOLMOD used to say "unstable" and
// CG to return the sum of both (2× C) with exit 0; now both refuse, naming the parts.
TEST(Disconnected, RefusedAlikeByEverySolver) {
  const qrl::Network two = two_copies(quasi_random(3), kShift);
  for (auto solver : {qrl::LinearSolver::cholmod, qrl::LinearSolver::cg, qrl::LinearSolver::automatic}) {
    try {
      qrl::static_stiffness(two, with_solver(solver));
      ADD_FAILURE() << "accepted a network of two unconnected parts";
    } catch (const qrl::UnstableLattice& e) {
      EXPECT_NE(std::string(e.what()).find("falls apart into 2 parts"), std::string::npos) << e.what();
    }
  }
}

// Joined by one bond (unstressed), the two copies are one connected network that is still floppy:
// two relative translations cost no energy. CHOLMOD broke down (exit 3) but CG stalled on its probe
// and refused as unconverged (exit 4); a floppy lattice is unstable whatever the solver.
TEST(Floppy, OneBondBetweenTwoLatticesIsRefusedAsFloppyByEverySolver) {
  const qrl::Network one = quasi_random(3);
  qrl::Network joined = two_copies(one, kShift);
  joined.add_bond(0, one.particle_count(), kShift.norm(), 1.0);
  for (auto solver : {qrl::LinearSolver::cholmod, qrl::LinearSolver::cg, qrl::LinearSolver::automatic}) {
    SCOPED_TRACE(static_cast<int>(solver));
    EXPECT_THROW(qrl::static_stiffness(joined, with_solver(solver)), qrl::UnstableLattice);
  }
}

// Bond stiffnesses log-uniform over 1e±100: every stiffness positive, so H is positive definite
// (the lattice is the rigid quasi-random one), but far beyond double precision. Refused as the
// solver's limit (exit 4), naming the conditioning, never as unstable (exit 3).
TEST(IllConditioned, LogUniformStiffnessesAreASolverLimitNotAnInstability) {
  const qrl::Network base = quasi_random(3);
  qrl::Network net(base.box());
  for (const auto& x : base.positions()) net.add_particle(x);
  unsigned state = 12345;  // a fixed linear congruential sequence: the same network on every run
  for (const auto& b : base.bonds()) {
    state = state * 1103515245u + 12345u;
    const double exponent = -100.0 + 200.0 * static_cast<double>(state >> 8) / static_cast<double>(1u << 24);
    net.add_bond(b.i, b.j, b.rest_length, std::pow(10.0, exponent));
  }
  for (auto solver : {qrl::LinearSolver::cholmod, qrl::LinearSolver::cg, qrl::LinearSolver::automatic}) {
    SCOPED_TRACE(static_cast<int>(solver));
    try {
      qrl::static_stiffness(net, with_solver(solver));
      ADD_FAILURE() << "accepted stiffnesses over 200 decades";
    } catch (const qrl::SolverFailure& e) {
      EXPECT_NE(std::string(e.what()).find("ill-conditioned"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
