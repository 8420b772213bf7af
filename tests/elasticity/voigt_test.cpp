// The public Voigt helpers: exact inverses of each other, and the Voigt dot product of an
// engineering strain with a stress is the tensor contraction ε:σ (the energy density's form).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>

#include "qrl/elasticity.hpp"

namespace {

Eigen::Matrix3d symmetric(const Eigen::Matrix3d& m) { return 0.5 * (m + m.transpose()); }

TEST(Voigt, StrainAndStressRoundTripExactly) {
  std::srand(3);
  for (int trial = 0; trial < 20; ++trial) {
    const qrl::Vector6d v = qrl::Vector6d::Random();
    // Halving then adding two halves is exact in binary floating point.
    EXPECT_EQ(qrl::strain_to_voigt(qrl::voigt_to_strain(v)), v);
    EXPECT_EQ(qrl::stress_to_voigt(qrl::voigt_to_stress(v)), v);
    const Eigen::Matrix3d t = symmetric(Eigen::Matrix3d::Random());
    EXPECT_EQ(qrl::voigt_to_stress(qrl::stress_to_voigt(t)), t);
  }
}

TEST(Voigt, EngineeringShearMakesTheDotProductTheContraction) {
  std::srand(5);
  const Eigen::Matrix3d e = symmetric(Eigen::Matrix3d::Random());
  const Eigen::Matrix3d s = symmetric(Eigen::Matrix3d::Random());
  const double contraction = (e.array() * s.array()).sum();
  // Nine products summed in two orders: a few ulps of the terms (each ≤ 1).
  EXPECT_NEAR(qrl::strain_to_voigt(e).dot(qrl::stress_to_voigt(s)), contraction, 1e-15 * 9);
  // ε12 of a pure shear e_6 = γ is γ/2 (conventions §4).
  qrl::Vector6d shear = qrl::Vector6d::Zero();
  shear[5] = 0.25;
  EXPECT_EQ(qrl::voigt_to_strain(shear)(0, 1), 0.125);
  EXPECT_EQ(qrl::voigt_to_strain(shear)(1, 0), 0.125);
}

}  // namespace
