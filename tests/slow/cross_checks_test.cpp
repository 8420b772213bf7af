// The cross-checks of qrl/cross_checks.hpp at N = 8 (2048 particles, ~40000 bonds), label slow
// (~40 s on two shared cores). Tolerances as derived in tests/stiffness/dynamic_test.cpp and
// tests/stiffness/nonlinear_test.cpp: one-sided dynamic within 3ε·max|C| (nonlinearity of the
// springs; the stopping error is ~tol·e^{−18}), nonlinear central differences within
// (5ε² + relative residual force)·max|C|.
#include <gtest/gtest.h>

#include <algorithm>

#include "qrl/cross_checks.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "support/lattices.hpp"

namespace {

using qrl::test::lattice;
class LargeLattice : public ::testing::TestWithParam<double> {};

TEST_P(LargeLattice, DynamicMatchesStatic) {
  const qrl::QrlParameters p = lattice(8, 0.67, GetParam());
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  const qrl::DynamicOptions o = qrl::test::paper_dynamic_options(p);
  const qrl::DynamicResult r = qrl::dynamic_stiffness(net, o);
  const double tol = 3 * o.strain * exact.cwiseAbs().maxCoeff();
  EXPECT_NEAR(r.columns(0, 0), exact(0, 0), tol);
  EXPECT_NEAR(r.columns(1, 0), exact(1, 0), tol);
  EXPECT_NEAR(r.columns(2, 0), exact(2, 0), tol);
  EXPECT_NEAR(r.columns(5, 5), exact(5, 5), tol);
  // Convergence is set by the friction (envelope e^{−βt/2m}), not by the size: ~1700–1900 steps
  // at N = 3, 4 and 8 alike.
  for (const auto& run : r.runs) EXPECT_LT(run.steps, 5000);
}

TEST_P(LargeLattice, NonlinearMatchesStatic) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(8, 0.67, GetParam()), 0);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  const qrl::NonlinearOptions o;
  const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, o);
  double force = 0;
  for (const auto& s : r.solves) force = std::max(force, s.relative_force);
  const double tol = (5 * o.strain * o.strain + force) * exact.cwiseAbs().maxCoeff();
  for (int J : r.measured)
    EXPECT_LT((r.columns.col(J) - exact.col(J)).cwiseAbs().maxCoeff(), tol) << "column " << J;
}

INSTANTIATE_TEST_SUITE_P(N8, LargeLattice, ::testing::Values(0.0, 1.0, -0.11),
                         [](const auto& info) {
                           return std::string(info.param == 0   ? "bonds"
                                              : info.param > 0 ? "angles"
                                                               : "negative_angles");
                         });

}  // namespace
