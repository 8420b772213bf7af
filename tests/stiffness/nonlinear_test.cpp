// The nonlinear cross-check (qrl/cross_checks.hpp): Ceres minimisation at ±ε, central differences
// of the energy-conjugate stress, against the exact static stiffness.
//
// Tolerances. C_J = (P(+ε) − P(−ε))/(2εV) differs from the linear C by
//  1. truncation: ⅙·ε²·∂³P/∂ε³, relative O(ε²) = 1e-8 with an O(1) coefficient (the geometric
//     nonlinearity of c/r springs and of angles has O(1) coefficients at every order; measured
//     with least squares: 4e-9 relative at ε = 1e-4 and 4e-7 at ε = 1e-3, i.e. 0.4·ε²);
//  2. incomplete minimisation: at a residual force f the stress is off by δP = Ξᵀ·H⁻¹·f, the
//     same operator that turned the initial non-affine force f0 into the relaxation part of the
//     stress, (C_Born − C)·ε, which is below max|C|·ε. So |δC| ≲ (|f|/|f0|)·max|C|, with
//     |f|/|f0| the relative residual force each solve reports (checked below to be under
//     accept_tolerance). For LBFGS that is ~1e-7..3e-6 (round-off of the energy stops its line
//     search); the measured C error is 20–50× below this bound (f is incoherent with Ξ),
//     ~5e-8. For least squares, ~1e-11..1e-9.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>

#include "qrl/cross_checks.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "support/lattices.hpp"

namespace {

using qrl::test::lattice;
using Case = qrl::test::SizeCase;


double largest_relative_force(const qrl::NonlinearResult& r) {
  double f = 0;
  for (const auto& s : r.solves) f = std::max(f, s.relative_force);
  return f;
}

// max |C − exact| over the measured columns.
double column_error(const qrl::NonlinearResult& r, const qrl::Matrix6d& exact) {
  double e = 0;
  for (int J : r.measured) e = std::max(e, (r.columns.col(J) - exact.col(J)).cwiseAbs().maxCoeff());
  return e;
}

class NonlinearAgainstStatic : public ::testing::TestWithParam<Case> {};

TEST_P(NonlinearAgainstStatic, LbfgsCentralDifferences) {
  const Case c = GetParam();
  const qrl::Network net = qrl::make_quasi_random_network(lattice(c.cells, 0.67, c.cphi0), 0);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  const double scale = exact.cwiseAbs().maxCoeff();
  qrl::NonlinearOptions o;  // the paper's load cases
  o.formulation = qrl::NonlinearFormulation::gradient_lbfgs;
  const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, o);
  EXPECT_EQ(r.formulation, "ceres GradientProblem (LBFGS)");
  ASSERT_EQ(r.solves.size(), 8u);  // e_1 and e_6, each at ±ε and ±2ε
  const double force = largest_relative_force(r);
  EXPECT_LE(force, o.accept_tolerance);
  for (const auto& s : r.solves) EXPECT_GT(s.iterations, 0);
  // Bounds 1 + 2 of the header.
  const double tol = (5 * o.strain * o.strain + force) * scale;
  EXPECT_LT(column_error(r, exact), tol) << "largest relative residual force " << force;
  EXPECT_NEAR(r.C(0, 0), exact(0, 0), tol);
  EXPECT_NEAR(r.C(3, 3), exact(5, 5), tol);
  // Issue 25: the estimate is not below the error (before: 2.1e-9 stated for 5.9e-9, N = 4, angles).
  EXPECT_GE(r.error_estimate * scale, column_error(r, exact));
}

INSTANTIATE_TEST_SUITE_P(Lattices, NonlinearAgainstStatic,
                         ::testing::Values(Case{"bonds_N3", 3, 0.0}, Case{"bonds_N4", 4, 0.0},
                                           Case{"angles_N3", 3, 1.0}, Case{"angles_N4", 4, 1.0},
                                           Case{"negative_angles_N3", 3, -0.11},
                                           Case{"negative_angles_N4", 4, -0.11}),
                         [](const auto& info) { return std::string(info.param.name); });

// Issue 25: over springs (negative ones by LBFGS, the others by least squares) and strains, with
// all six load cases, the actual error never exceeds error_estimate; and at the case
// (N = 4, c_φ0 = 1, all load cases), where 2.1e-9 was stated for an actual 5.9e-9.
TEST(Nonlinear, EstimateIsNotBelowTheErrorOnAllLoadCases) {
  struct Run {
    int cells;
    double cphi0, strain;
  };
  for (const Run& run : {Run{3, 0.0, 1e-4}, Run{3, 0.0, 1e-3}, Run{3, 1.0, 1e-4}, Run{3, 1.0, 1e-3},
                         Run{3, -0.11, 1e-4}, Run{3, -0.11, 1e-3}, Run{4, 1.0, 1e-4}}) {
    const qrl::Network net = qrl::make_quasi_random_network(lattice(run.cells, 0.67, run.cphi0), 0);
    const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
    qrl::NonlinearOptions o;
    o.load_cases = qrl::LoadCases::all;
    o.strain = run.strain;
    const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, o);
    EXPECT_GE(r.error_estimate * exact.cwiseAbs().maxCoeff(), column_error(r, exact))
        << "N = " << run.cells << ", c_phi0 = " << run.cphi0 << ", strain " << run.strain;
  }
}

// Central differences at ε and 2ε, extrapolated (issue 25): the correction applied,
// truncation_error, is the O(ε²) truncation of D(ε) — a hundredfold for ten times the strain —
// and the extrapolated C lies inside its estimate at both strains; with the truncation removed,
// ten times the strain no longer moves the error a hundredfold.
TEST(Nonlinear, ExtrapolationRemovesTheSecondOrderTruncation) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.67, 1.0), 0);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  const double scale = exact.cwiseAbs().maxCoeff();
  qrl::NonlinearOptions o;
  o.formulation = qrl::NonlinearFormulation::least_squares;
  o.load_cases = qrl::LoadCases::all;
  const qrl::NonlinearResult small = qrl::nonlinear_stiffness(net, o);
  EXPECT_EQ(small.formulation, "ceres least squares (LM, sparse Cholesky)");
  // Gauss–Newton on a nearly zero-residual problem converges to the gradient's round-off.
  EXPECT_LT(largest_relative_force(small), 1e-8);
  ASSERT_EQ(small.solves.size(), 24u);
  const double e_small = (small.C - exact).cwiseAbs().maxCoeff();
  EXPECT_LE(e_small, small.error_estimate * scale);
  EXPECT_LT(small.asymmetry, 1e-7 * scale);  // C_IJ, C_JI from different solves
  o.strain = 1e-3;
  const qrl::NonlinearResult large = qrl::nonlinear_stiffness(net, o);
  const double e_large = (large.C - exact).cwiseAbs().maxCoeff();
  EXPECT_LE(e_large, large.error_estimate * scale);
  // The correction is the O(ε²) truncation: ×100 for ×10 the strain (30 … 300 allows the O(ε⁴)
  // part and round-off of the small one).
  EXPECT_GT(large.truncation_error / small.truncation_error, 30.0);
  EXPECT_LT(large.truncation_error / small.truncation_error, 300.0);
  // What is left after it is O(ε⁴) (1e-12 relative at ε = 1e-3 for coefficients of order 1): far
  // below the O(ε²) truncation the correction removed.
  EXPECT_LT(e_large, 0.01 * large.truncation_error * scale) << e_small << " " << e_large;
}

// A copy of `net` with every `every`-th bond's stiffness times `factor`, lengths times
// `length` and all stiffnesses times `stiffness` (bond k in energy/length²).
qrl::Network modified(const qrl::Network& net, int every, double factor, double length = 1,
                      double stiffness = 1) {
  qrl::Network out(net.box() * length);
  for (const auto& x : net.positions()) out.add_particle(x * length);
  for (size_t b = 0; b < net.bonds().size(); ++b) {
    const auto& bond = net.bonds()[b];
    const double k = bond.stiffness * stiffness * (b % every == 0 ? factor : 1.0);
    out.add_bond(bond.i, bond.j, bond.rest_length * length, k);
  }
  for (const auto& a : net.angles())
    out.add_angle(a.vertex, a.arm1, a.arm2, a.rest_angle, a.stiffness * stiffness * length * length);
  return out;
}

// The default (automatic: least squares for k >= 0) at N = 8, the size where LBFGS took ~50 s:
// within the derived bound 1 + 2 of the header, with 2 as the result's own solver_error; the
// truncation estimate is of the measured order (truncation dominates here: f ~ 1e-10).
TEST(Nonlinear, AutomaticMatchesStaticAtN8) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(8, 0.67, 0.0), 0);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  const double scale = exact.cwiseAbs().maxCoeff();
  const qrl::NonlinearOptions o;
  const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, o);
  EXPECT_EQ(r.formulation, "ceres least squares (LM, CGNR)");
  EXPECT_LE(r.solver_error, o.error_tolerance);
  const double error = column_error(r, exact);
  EXPECT_LT(error, (5 * o.strain * o.strain + r.solver_error) * scale);
  EXPECT_DOUBLE_EQ(r.error_estimate, r.solver_error + r.truncation_error);
  EXPECT_LT(r.truncation_error, 5 * o.strain * o.strain);
  EXPECT_GT(r.error_estimate * scale, 0.1 * error);
}

// Issue 11: every 10th bond 1e8 times stiffer. LBFGS returned C_11 0.8 % and C_66 3 % off with a
// residual force of 2e-8 relative (accepted); the solver error estimate f·max|C_Born|/max|C| is
// ~1e6·f there, so the result is refused, whichever formulation.
TEST(Nonlinear, StiffnessContrastIsRefused) {
  const qrl::Network net = modified(qrl::make_quasi_random_network(lattice(3, 0.67, 0.0), 0), 10, 1e8);
  qrl::NonlinearOptions o;
  EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::SolverFailure);
  o.formulation = qrl::NonlinearFormulation::gradient_lbfgs;
  o.max_iterations = 2000;
  EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::SolverFailure);
}

// A moderate contrast (1e4) is within reach: the result comes back, and its error (larger than
// without contrast: the stiff bonds make the response more nonlinear) is covered by the
// estimate.
TEST(Nonlinear, ModerateContrastIsWithinItsEstimate) {
  const qrl::Network net = modified(qrl::make_quasi_random_network(lattice(3, 0.67, 0.0), 0), 10, 1e4);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  const double scale = exact.cwiseAbs().maxCoeff();
  const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net);
  EXPECT_LT(column_error(r, exact), 3 * r.error_estimate * scale) << r.error_estimate;
}

// Natural units: scaling lengths and stiffnesses by powers of two gives the same C scaled back
// exactly, and 1e±150 neither overflows nor underflows (squares of lengths would).
TEST(Nonlinear, WorksInNaturalUnits) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.67, 1.0), 0);
  const qrl::NonlinearResult base = qrl::nonlinear_stiffness(net);
  const double L = std::ldexp(1.0, 20), K = std::ldexp(1.0, -30);
  const qrl::NonlinearResult scaled = qrl::nonlinear_stiffness(modified(net, 1, 1.0, L, K));
  for (int J : base.measured)
    for (int I = 0; I < 6; ++I)
      EXPECT_EQ(scaled.columns(I, J), base.columns(I, J) * K / L) << I << " " << J;
  const qrl::NonlinearResult extreme = qrl::nonlinear_stiffness(modified(net, 1, 1.0, 1e150, 1e-150));
  const double scale = base.C.cwiseAbs().maxCoeff();
  for (int J : base.measured)
    for (int I = 0; I < 6; ++I)
      // Not powers of two: the scaled positions round differently, so the minimisation ends
      // elsewhere within its solver error.
      EXPECT_NEAR(extreme.columns(I, J) * 1e300, base.columns(I, J),
                  (base.solver_error + extreme.solver_error) * scale);
}

TEST(Nonlinear, LeastSquaresRefusesNegativeStiffness) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.67, -0.11), 0);
  qrl::NonlinearOptions o;
  o.formulation = qrl::NonlinearFormulation::least_squares;
  EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::InvalidInput);
}

TEST(Nonlinear, UnreachedToleranceIsAFailureNotAResult) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.67, 0.0), 0);
  qrl::NonlinearOptions o;
  o.formulation = qrl::NonlinearFormulation::gradient_lbfgs;
  o.max_iterations = 3;  // LBFGS needs ~100–300 here
  EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::SolverFailure);
  o = qrl::NonlinearOptions{};
  o.formulation = qrl::NonlinearFormulation::gradient_lbfgs;
  // Below LBFGS's round-off floor (~1e-7): it stops short and the result is refused.
  o.gradient_tolerance = o.accept_tolerance = 1e-12;
  EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::SolverFailure);
}

TEST(Nonlinear, RefusesInvalidOptions) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.67, 0.0), 0);
  const auto refuse = [&net](auto change) {
    qrl::NonlinearOptions o;
    change(o);
    EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::InvalidInput);
  };
  refuse([](qrl::NonlinearOptions& o) { o.strain = -1e-4; });
  refuse([](qrl::NonlinearOptions& o) { o.gradient_tolerance = 0; });
  refuse([](qrl::NonlinearOptions& o) { o.accept_tolerance = 1e-12; });  // below gradient_tolerance
  refuse([](qrl::NonlinearOptions& o) { o.max_iterations = 0; });
  refuse([](qrl::NonlinearOptions& o) { o.error_tolerance = 0; });
}

}  // namespace
