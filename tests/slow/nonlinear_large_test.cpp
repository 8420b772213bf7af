// The nonlinear cross-check at the sizes of issue 12 (label slow: minutes). N = 20 bonds only
// (32000 particles) ended in exit 4 after 3.6 s (LBFGS stalled at a residual force 1.03e-5);
// the automatic formulation now takes least squares (LM, CGNR) there. N = 12 with negative
// angle stiffness must use LBFGS. Tolerance as in tests/stiffness/nonlinear_test.cpp: the
// measured columns within (5ε² + solver_error)·max|C| of static.
#include <gtest/gtest.h>

#include <ostream>

#include "qrl/cross_checks.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "support/lattices.hpp"

namespace {

struct Case {
  const char* name;
  int cells;
  double cphi0;
  const char* formulation;
};

// Printed by name in test listings (gtest would print the struct's bytes).
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name << " (N = " << c.cells << ", c_phi0 = " << c.cphi0 << ", " << c.formulation << ")";
}

class NonlinearLarge : public ::testing::TestWithParam<Case> {};

TEST_P(NonlinearLarge, MatchesStatic) {
  const Case c = GetParam();
  const qrl::Network net = qrl::make_quasi_random_network(qrl::test::lattice(c.cells, 0.67, c.cphi0), 0);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  const qrl::NonlinearOptions o;
  const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, o);
  EXPECT_EQ(r.formulation, c.formulation);
  EXPECT_LE(r.solver_error, o.error_tolerance);
  const double tol = (5 * o.strain * o.strain + r.solver_error) * exact.cwiseAbs().maxCoeff();
  for (int J : r.measured)
    EXPECT_LT((r.columns.col(J) - exact.col(J)).cwiseAbs().maxCoeff(), tol) << "column " << J;
}

INSTANTIATE_TEST_SUITE_P(
    Issue12, NonlinearLarge,
    ::testing::Values(Case{"bonds_N20", 20, 0.0, "ceres least squares (LM, CGNR)"},
                      Case{"angles_N20", 20, 1.0, "ceres least squares (LM, CGNR)"},
                      Case{"negative_angles_N12", 12, -0.11, "ceres GradientProblem (LBFGS)"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
