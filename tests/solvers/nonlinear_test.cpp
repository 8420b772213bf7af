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

#include "qrl/cross_checks.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace {

qrl::QrlParameters lattice(int cells, double cphi0) {
  qrl::QrlParameters p;
  p.cells = cells;
  p.kdev = 0.67;
  p.c_phi0 = cphi0;
  p.L_min = 1.7;
  return p;
}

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

struct Case {
  const char* name;
  int cells;
  double cphi0;
};

class NonlinearAgainstStatic : public ::testing::TestWithParam<Case> {};

TEST_P(NonlinearAgainstStatic, LbfgsCentralDifferences) {
  const Case c = GetParam();
  const qrl::Network net = qrl::make_quasi_random_network(lattice(c.cells, c.cphi0), 0);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  const double scale = exact.cwiseAbs().maxCoeff();
  qrl::NonlinearOptions o;  // LBFGS, the paper's load cases
  const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, o);
  EXPECT_EQ(r.formulation, "ceres GradientProblem (LBFGS)");
  ASSERT_EQ(r.solves.size(), 4u);  // e_1 and e_6, each at ±ε
  const double force = largest_relative_force(r);
  EXPECT_LE(force, o.accept_tolerance);
  for (const auto& s : r.solves) EXPECT_GT(s.iterations, 0);
  // Bounds 1 + 2 of the header.
  const double tol = (5 * o.strain * o.strain + force) * scale;
  EXPECT_LT(column_error(r, exact), tol) << "largest relative residual force " << force;
  EXPECT_NEAR(r.C(0, 0), exact(0, 0), tol);
  EXPECT_NEAR(r.C(3, 3), exact(5, 5), tol);
}

INSTANTIATE_TEST_SUITE_P(Lattices, NonlinearAgainstStatic,
                         ::testing::Values(Case{"bonds_N3", 3, 0.0}, Case{"bonds_N4", 4, 0.0},
                                           Case{"angles_N3", 3, 1.0}, Case{"angles_N4", 4, 1.0},
                                           Case{"negative_angles_N3", 3, -0.11},
                                           Case{"negative_angles_N4", 4, -0.11}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Nonlinear, LeastSquaresIsSecondOrderInTheStrain) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 1.0), 0);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  const double scale = exact.cwiseAbs().maxCoeff();
  qrl::NonlinearOptions o;
  o.formulation = qrl::NonlinearFormulation::least_squares;
  o.load_cases = qrl::LoadCases::all;
  const qrl::NonlinearResult small = qrl::nonlinear_stiffness(net, o);
  EXPECT_EQ(small.formulation, "ceres least squares (LM, sparse Cholesky)");
  ASSERT_EQ(small.solves.size(), 12u);
  // Gauss–Newton on a nearly zero-residual problem converges to the gradient's round-off.
  EXPECT_LT(largest_relative_force(small), 1e-8);
  const double e_small = (small.C - exact).cwiseAbs().maxCoeff();
  EXPECT_LT(e_small, (5 * o.strain * o.strain + largest_relative_force(small)) * scale);
  EXPECT_LT(small.asymmetry, 1e-7 * scale);  // C_IJ, C_JI from different solves, each O(ε²)
  // Ten times the strain: the error grows a hundredfold if it is the O(ε²) truncation (and not
  // the solver: the residual-force part stays ≤ 1e-9·max|C|, 1/400 of e_large).
  o.strain = 1e-3;
  const qrl::NonlinearResult large = qrl::nonlinear_stiffness(net, o);
  const double e_large = (large.C - exact).cwiseAbs().maxCoeff();
  EXPECT_LT(e_large, 5 * o.strain * o.strain * scale);
  EXPECT_GT(e_large / e_small, 30.0) << e_small << " " << e_large;
  EXPECT_LT(e_large / e_small, 300.0) << e_small << " " << e_large;
}

TEST(Nonlinear, LeastSquaresRefusesNegativeStiffness) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, -0.11), 0);
  qrl::NonlinearOptions o;
  o.formulation = qrl::NonlinearFormulation::least_squares;
  EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::InvalidInput);
}

TEST(Nonlinear, UnreachedToleranceIsAFailureNotAResult) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.0), 0);
  qrl::NonlinearOptions o;
  o.max_iterations = 3;  // LBFGS needs ~100–300 here
  EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::SolverFailure);
  o = qrl::NonlinearOptions{};
  // Below LBFGS's round-off floor (~1e-7): it stops short and the result is refused.
  o.gradient_tolerance = o.accept_tolerance = 1e-12;
  EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::SolverFailure);
}

TEST(Nonlinear, RefusesInvalidOptions) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.0), 0);
  const auto refuse = [&net](auto change) {
    qrl::NonlinearOptions o;
    change(o);
    EXPECT_THROW(qrl::nonlinear_stiffness(net, o), qrl::InvalidInput);
  };
  refuse([](qrl::NonlinearOptions& o) { o.strain = -1e-4; });
  refuse([](qrl::NonlinearOptions& o) { o.gradient_tolerance = 0; });
  refuse([](qrl::NonlinearOptions& o) { o.accept_tolerance = 1e-12; });  // below gradient_tolerance
  refuse([](qrl::NonlinearOptions& o) { o.max_iterations = 0; });
}

}  // namespace
