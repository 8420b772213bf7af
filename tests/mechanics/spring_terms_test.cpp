#include "mechanics/spring_terms.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mechanics/random_network.hpp"

namespace qrl::internal {
namespace {

using qrl::test::close_relative;
using qrl::test::Uniform;

// Central differences with step h on O(1) arms: truncation error ~h²·|f'''|/6 ≈ 1e-11 and
// round-off ~ε·|f|/h ≈ 1e-11 for h = 1e-5, so 1e-8 relative has a wide margin; the functions
// here have third derivatives of order 1 (arms of length ~1, angles away from 0 and π).
constexpr double kStep = 1e-5;
constexpr double kFiniteDifferenceTolerance = 1e-8;

Eigen::Vector3d random_arm(Uniform& uniform) {
  return Eigen::Vector3d(uniform(-1.5, 1.5), uniform(-1.5, 1.5), uniform(-1.5, 1.5));
}

// A pair of arms at an angle with sin θ > 0.3, so θ is smooth around them.
void random_arms(Uniform& uniform, Eigen::Vector3d& a, Eigen::Vector3d& b) {
  do {
    a = random_arm(uniform);
    b = random_arm(uniform);
  } while (a.norm() < 0.5 || b.norm() < 0.5 || std::sin(angle(a, b)) < 0.3);
}

TEST(SpringTerms, LengthDerivativesMatchFiniteDifferences) {
  Uniform uniform(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d a = random_arm(uniform) + Eigen::Vector3d(2, 0, 0);  // |a| ≥ 0.5
    EXPECT_DOUBLE_EQ(length(a), a.norm());
    Eigen::Vector3d grad_fd;
    Eigen::Matrix3d hess_fd;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d h = kStep * Eigen::Vector3d::Unit(c);
      grad_fd[c] = (length(a + h) - length(a - h)) / (2 * kStep);
      hess_fd.col(c) = (length_gradient(a + h) - length_gradient(a - h)) / (2 * kStep);
    }
    EXPECT_TRUE(close_relative(length_gradient(a), grad_fd, kFiniteDifferenceTolerance));
    EXPECT_TRUE(close_relative(length_hessian(a), hess_fd, kFiniteDifferenceTolerance));
  }
}

// Tolerance 1e-15: two ulps at θ ~ 2 (the arms, e.g. √3, are themselves rounded).
TEST(SpringTerms, AngleOfKnownConfigurations) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  EXPECT_NEAR(angle(x, 3 * Eigen::Vector3d::UnitY()), M_PI / 2, 1e-15);
  EXPECT_NEAR(angle(2 * x, Eigen::Vector3d(1, 1, 0)), M_PI / 4, 1e-15);
  EXPECT_NEAR(angle(x, Eigen::Vector3d(-1, 0, std::sqrt(3.0))), 2 * M_PI / 3, 1e-15);
  EXPECT_EQ(angle(x, 5 * x), 0.0);
  EXPECT_EQ(angle(x, -x), M_PI);
}

// Near θ = 0 the angle keeps full relative accuracy and near π full absolute accuracy: atan2 of
// |a×b| and a·b, where acos(â·b̂) would return exactly 0 (resp. π) for δ below ~1e-8.
TEST(SpringTerms, AngleIsAccurateForNearlyCollinearArms) {
  const Eigen::Vector3d a(2.0, 0.0, 0.0);
  for (double delta : {1e-4, 1e-8, 1e-12}) {
    const Eigen::Vector3d b(0.7 * std::cos(delta), 0.7 * std::sin(delta), 0.0);
    const Eigen::Vector3d c(-0.7 * std::cos(delta), 0.0, 0.7 * std::sin(delta));
    // Relative error of a few ε: cross product and atan2 each add ~1 ulp.
    EXPECT_NEAR(angle(a, b), delta, 4e-16 * delta) << delta;
    // Absolute error bounded by the ulp of π (4.4e-16) plus the arm's own rounding.
    EXPECT_NEAR(angle(a, c), M_PI - delta, 1e-15) << delta;
  }
}

// Also checks the implementation's (â×n)/|a| form against the textbook formula
// ∂θ/∂a = (cos θ·â − b̂)/(|a| sin θ).
TEST(SpringTerms, AngleGradientMatchesClosedFormAndFiniteDifferences) {
  Uniform uniform(12);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Vector3d a, b;
    random_arms(uniform, a, b);
    const Vector6d g = angle_gradient(a, b);
    const double theta = angle(a, b);
    const Eigen::Vector3d ah = a.normalized(), bh = b.normalized();
    Vector6d closed;
    closed << (std::cos(theta) * ah - bh) / (a.norm() * std::sin(theta)),
        (std::cos(theta) * bh - ah) / (b.norm() * std::sin(theta));
    // Two evaluations of the same formula: round-off only (sin θ > 0.3 bounds the amplification).
    EXPECT_TRUE(close_relative(g, closed, 1e-13));

    Vector6d fd;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d h = kStep * Eigen::Vector3d::Unit(c);
      fd[c] = (angle(a + h, b) - angle(a - h, b)) / (2 * kStep);
      fd[3 + c] = (angle(a, b + h) - angle(a, b - h)) / (2 * kStep);
    }
    EXPECT_TRUE(close_relative(g, fd, kFiniteDifferenceTolerance));
    // θ is invariant under scaling either arm: the gradient is perpendicular to its arm.
    EXPECT_NEAR(g.head<3>().dot(a), 0.0, 1e-14);
    EXPECT_NEAR(g.tail<3>().dot(b), 0.0, 1e-14);
  }
}

TEST(SpringTerms, AngleHessianMatchesFiniteDifferencesOfGradient) {
  Uniform uniform(13);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Vector3d a, b;
    random_arms(uniform, a, b);
    const Matrix6d h = angle_hessian(a, b);
    Matrix6d fd;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d step = kStep * Eigen::Vector3d::Unit(c);
      fd.col(c) = (angle_gradient(a + step, b) - angle_gradient(a - step, b)) / (2 * kStep);
      fd.col(3 + c) = (angle_gradient(a, b + step) - angle_gradient(a, b - step)) / (2 * kStep);
    }
    EXPECT_TRUE(close_relative(h, fd, kFiniteDifferenceTolerance));
    // Symmetric by construction up to round-off.
    EXPECT_TRUE(close_relative(h, Matrix6d(h.transpose()), 1e-14));
  }
}

// The gradient blows up as 1/sin θ near 0 and π (θ is not differentiable there), but stays
// finite and consistent at moderate angles: a spring at 1e-3 rad still differentiates cleanly.
TEST(SpringTerms, AngleGradientNearCollinearIsLargeButFinite) {
  const Eigen::Vector3d a(1.0, 0.0, 0.0);
  const double delta = 1e-3;
  const Eigen::Vector3d b(std::cos(delta), std::sin(delta), 0.0);
  const Vector6d g = angle_gradient(a, b);
  EXPECT_TRUE(g.allFinite());
  // In-plane: ∂θ/∂a = −ŷ/|a| exactly, whatever θ.
  EXPECT_NEAR(g[1], -1.0, 1e-12);
  EXPECT_TRUE(angle_hessian(a, b).allFinite());
  EXPECT_GT(angle_hessian(a, b).cwiseAbs().maxCoeff(), 0.5 / delta);  // the cot θ term
}

}  // namespace
}  // namespace qrl::internal
