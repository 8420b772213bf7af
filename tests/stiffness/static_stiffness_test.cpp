#include "qrl/stiffness.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "support/newton_oracle.hpp"
#include "support/lattices.hpp"

namespace {

using qrl::relative_difference;

// N = 3: small enough for the dense Newton oracle.
qrl::QrlParameters small(double kdev, double cphi0 = 0.0, double lmin = 1.7) {
  return qrl::test::lattice(3, kdev, cphi0, lmin);
}

qrl::StaticOptions with_solver(qrl::LinearSolver s) {
  qrl::StaticOptions o;
  o.solver = s;
  return o;
}

TEST(StaticStiffness, PerfectFccEqualsClosedForm) {
  const qrl::Network net = qrl::make_quasi_random_network(small(0.0), 0);
  const qrl::StiffnessResult r = qrl::static_stiffness(net);
  const double C11 = std::sqrt(2.0) + 2.0 + 2.0 * std::sqrt(6.0);
  const double C12 = std::sqrt(2.0) / 2.0 + std::sqrt(6.0);
  qrl::Matrix6d expected = qrl::Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) expected(i, j) = i == j ? C11 : C12;
    expected(i + 3, i + 3) = C12;
  }
  // The Born sum over ~2300 bonds accumulates rounding of order 1e-16·sqrt(M) relative; 1e-12
  // leaves four orders of margin, while any missing bond would change C by ~1e-3.
  EXPECT_LT(relative_difference(r.C, expected), 1e-12);
  EXPECT_FALSE(r.diagnostics.relaxed);  // every site is an inversion centre: Ξ = 0, no solve
  EXPECT_EQ(r.diagnostics.solver, "none");
  EXPECT_EQ(r.diagnostics.hessian_nonzeros, 0);  // H was not even assembled
}

struct Case {
  const char* name;
  double kdev, cphi0, lmin;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name << " (kdev " << c.kdev << ", cphi0 " << c.cphi0 << ", lmin " << c.lmin << ")";
}

class AgainstFiniteStrain : public ::testing::TestWithParam<Case> {};

TEST_P(AgainstFiniteStrain, CholmodAndCgMatchNewtonRelaxation) {
  const Case c = GetParam();
  const qrl::Network net = qrl::make_quasi_random_network(small(c.kdev, c.cphi0, c.lmin), 0);
  if (c.cphi0 != 0) {
    ASSERT_GT(net.angles().size(), 0u);
  }
  const qrl::StiffnessResult chol = qrl::static_stiffness(net, with_solver(qrl::LinearSolver::cholmod));
  EXPECT_TRUE(chol.diagnostics.relaxed);
  // Residual of a backward-stable Cholesky solve: ~κ·1e-16 with κ(H) ≲ 1e4 here.
  EXPECT_LT(chol.diagnostics.residual, 1e-10);
  // Newton relaxes to |g| < 1e-15; central differences with h = 1e-5 have truncation error
  // ~h²·|∂³W| ≈ 1e-10 relative and rounding ~1e-16/h ≈ 1e-11: 1e-6 is the bound with
  // four orders of margin.
  const qrl::Matrix6d fd = qrl::testing::finite_strain_stiffness(net, 1e-5);
  EXPECT_LT(relative_difference(chol.C, fd), 1e-6) << "cholmod\n" << chol.C << "\nfinite strain\n" << fd;
  if (c.cphi0 >= 0) {
    qrl::StaticOptions cg = with_solver(qrl::LinearSolver::cg);
    cg.cg_tolerance = 1e-12;
    const qrl::StiffnessResult it = qrl::static_stiffness(net, cg);
    // The error of C is quadratic in the CG residual (variational form), ~1e-24·κ: the two
    // solvers agree to round-off of the Born sum, 1e-12 relative.
    EXPECT_LT(relative_difference(it.C, chol.C), 1e-12);
    EXPECT_GT(it.diagnostics.iterations, 0);
  }
  // C symmetric: computed from symmetric operations, asymmetry is round-off of O(1) entries.
  EXPECT_LT(chol.diagnostics.asymmetry, 1e-12 * chol.C.cwiseAbs().maxCoeff());
}

INSTANTIATE_TEST_SUITE_P(Networks, AgainstFiniteStrain,
                         ::testing::Values(Case{"bonds", 0.67, 0.0, 1.7},
                                           Case{"angles", 0.67, 1.0, 1.7},
                                           Case{"negative_angles", 0.67, -0.11, 1.7},
                                           Case{"many_angles", 0.5, 0.5, 1.45}),
                         [](const auto& info) { return std::string(info.param.name); });

// Rotating the network by 90° about z maps x → y, y → −x: C_11 ↔ C_22, C_13 ↔ C_23, C_44 ↔ C_55.
TEST(StaticStiffness, RotationPermutesComponents) {
  const qrl::Network net = qrl::make_quasi_random_network(small(0.6, 0.3, 1.7), 0);
  qrl::Network rotated(Eigen::Vector3d(net.box()(1), net.box()(0), net.box()(2)));
  for (const auto& x : net.positions()) rotated.add_particle(Eigen::Vector3d(net.box()(1) - x(1), x(0), x(2)));
  for (const auto& b : net.bonds()) rotated.add_bond(b.i, b.j, b.rest_length, b.stiffness);
  for (const auto& a : net.angles()) rotated.add_angle(a.vertex, a.arm1, a.arm2, a.rest_angle, a.stiffness);
  const qrl::Matrix6d C = qrl::static_stiffness(net).C;
  const qrl::Matrix6d R = qrl::static_stiffness(rotated).C;
  // Voigt index map for the rotation, with the sign of shear components that flip.
  const int map[6] = {1, 0, 2, 4, 3, 5};
  const double sign[6] = {1, 1, 1, -1, 1, -1};
  qrl::Matrix6d expected;
  for (int I = 0; I < 6; ++I)
    for (int J = 0; J < 6; ++J) expected(map[I], map[J]) = sign[I] * sign[J] * C(I, J);
  // Same springs, same arithmetic up to reordering of sums: round-off only.
  EXPECT_LT(relative_difference(R, expected), 1e-11);
}

TEST(StaticStiffness, LinearInStiffnessAndScaleFreeInLength) {
  qrl::QrlParameters p = small(0.67, 0.5, 1.7);
  const qrl::Matrix6d C = qrl::static_stiffness(qrl::make_quasi_random_network(p, 0)).C;
  qrl::QrlParameters stiff = p;
  stiff.c_L = 7.5;
  const qrl::Matrix6d Cs = qrl::static_stiffness(qrl::make_quasi_random_network(stiff, 0)).C;
  EXPECT_LT(relative_difference(Cs / 7.5, C), 1e-12);  // exact scaling up to round-off
  qrl::QrlParameters big = p;
  big.d = 1e3;
  const qrl::Matrix6d Cb = qrl::static_stiffness(qrl::make_quasi_random_network(big, 0)).C;
  // C has units c_L/d: C·d is unchanged. Positions scale exactly by powers of ten only up to
  // rounding, so agreement is to the relative round-off of the geometry, ~1e-13.
  EXPECT_LT(relative_difference(Cb * 1e3, C), 1e-11);
}

TEST(StaticStiffness, CubicComponentsMatchFullTensor) {
  const qrl::Network net = qrl::make_quasi_random_network(small(0.67), 0);
  const qrl::Matrix6d full = qrl::static_stiffness(net).C;
  qrl::StaticOptions o;
  o.components = qrl::Components::cubic;
  const qrl::StiffnessResult cubic = qrl::static_stiffness(net, o);
  EXPECT_FALSE(cubic.complete);
  EXPECT_NEAR(cubic.paper.C11, full(0, 0), 1e-12 * full(0, 0));
  EXPECT_NEAR(cubic.paper.C12, 0.5 * (full(1, 0) + full(2, 0)), 1e-12 * full(0, 0));
  EXPECT_NEAR(cubic.paper.C44, full(5, 5), 1e-12 * full(0, 0));
  // Only C_11 and C_66 are entries of C that cubic mode measures; nothing else is invented.
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      EXPECT_EQ(std::isnan(cubic.C(i, j)), !((i == 0 && j == 0) || (i == 5 && j == 5))) << i << ", " << j;
  EXPECT_EQ(cubic.C(0, 0), cubic.paper.C11);
  EXPECT_EQ(cubic.C(5, 5), cubic.paper.C44);
  const qrl::Moduli m = qrl::analyze(cubic);
  EXPECT_EQ(m.C12, cubic.paper.C12);
  EXPECT_TRUE(std::isnan(m.A_U) && std::isnan(m.K_H));
  EXPECT_TRUE(std::isnan(cubic.diagnostics.min_eigenvalue_C));
}

TEST(StaticStiffness, FloppyLatticeIsRefused) {
  // a_cut = 0.9 d with k_dev = 0.5: many particles keep fewer than 3 bonds.
  qrl::QrlParameters p = small(0.5, 0.0, 0.9);
  p.a_cut = 0.9;
  EXPECT_THROW(qrl::static_stiffness(qrl::make_quasi_random_network(p, 0)), qrl::UnstableLattice);
}

TEST(StaticStiffness, StronglyNegativeAngleSpringsAreUnstable) {
  const qrl::Network net = qrl::make_quasi_random_network(small(0.67, -5.0, 1.0), 0);
  EXPECT_THROW(qrl::static_stiffness(net), qrl::UnstableLattice);
}

TEST(StaticStiffness, PrestressedNetworkIsRefused) {
  qrl::Network net(Eigen::Vector3d(10, 10, 10));
  net.add_particle({1, 1, 1});
  net.add_particle({2, 1, 1});
  net.add_bond(0, 1, 1.5, 1.0);  // actual length 1
  EXPECT_THROW(qrl::static_stiffness(net), qrl::InvalidInput);
}

}  // namespace
