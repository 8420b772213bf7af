#include "mechanics/energy.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "mechanics/random_network.hpp"
#include "mechanics/spring_system.hpp"

namespace qrl::internal {
namespace {

using qrl::test::close_relative;
using qrl::test::Uniform;

// Central differences with h = 1e-5 (a step of that length, also along random directions):
// truncation ~h²·|f'''|/6 and round-off ~ε·|f|/h ≈ 1e-11, against derivatives of order 1. The
// bonds have |f'''| ~ 1; the angle terms' third derivatives grow like 1/sin³θ, and with
// sin θ ≳ 0.15 (the helper's 0.2 less the displacement below) they reach a few hundred, so the
// truncation error is up to ~1e-8 relative (observed: ≤ 5e-10). 1e-7.
constexpr double kStep = 1e-5;
constexpr double kFiniteDifferenceTolerance = 1e-7;

// A random network away from rest, particles displaced from their reference positions and the
// box sheared and rotated (a general, non-symmetric box matrix), so that every term of the
// energy and its derivatives is exercised.
struct State {
  SpringSystem system;
  Eigen::Matrix3d box;
  Eigen::VectorXd x;
};

State random_state(std::uint64_t seed) {
  qrl::test::RandomNetworkOptions options;
  options.seed = seed;
  const Network net = qrl::test::random_network(options);
  State s{make_spring_system(net), Eigen::Matrix3d::Zero(), reference_coordinates(net)};
  Uniform uniform(seed + 1000);
  Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 9; ++i) f(i % 3, i / 3) += uniform(-0.03, 0.03);
  s.box = f * net.box().asDiagonal();
  for (Eigen::Index i = 0; i < s.x.size(); ++i) s.x[i] += uniform(-0.05, 0.05);
  return s;
}

double energy(const State& s, const Eigen::Matrix3d& box, const Eigen::VectorXd& x) {
  return evaluate_energy(s.system, box, x, nullptr).energy;
}

Eigen::VectorXd gradient(const State& s, const Eigen::VectorXd& x) {
  Eigen::VectorXd g;
  evaluate_energy(s.system, s.box, x, &g);
  return g;
}

// x → F·x for every particle.
Eigen::VectorXd deform(const Eigen::Matrix3d& f, const Eigen::VectorXd& x) {
  Eigen::VectorXd y(x.size());
  for (Eigen::Index p = 0; p < x.size() / 3; ++p) y.segment<3>(3 * p) = f * x.segment<3>(3 * p);
  return y;
}

TEST(Energy, RandomNetworkHasBondsAndAnglesAwayFromRest) {
  const State s = random_state(1);
  EXPECT_GT(s.system.bonds.size(), 30u);
  EXPECT_EQ(s.system.angles.size(), 30u);
  EXPECT_GT(energy(s, s.box, s.x), 0.1);
}

TEST(Energy, SingleBondAcrossTheBoundary) {
  Network net(Eigen::Vector3d(10, 10, 10));
  net.add_particle({0.5, 1, 1});
  net.add_particle({9.5, 1, 1});  // 1 apart through the boundary at x = 0
  net.add_bond(0, 1, 0.8, 2.0);
  const SpringSystem system = make_spring_system(net);
  Eigen::VectorXd g;
  const EnergyTerms terms =
      evaluate_energy(system, net.box().asDiagonal(), reference_coordinates(net), &g);
  EXPECT_NEAR(terms.energy, 0.5 * 2.0 * 0.2 * 0.2, 1e-15);
  // Stretched by 0.2 along the arm 0 → 1, which points in −x: the force k·0.2 pulls them together.
  Eigen::VectorXd expected(6);
  expected << 0.4, 0, 0, -0.4, 0, 0;
  EXPECT_TRUE(close_relative(g, expected, 1e-14));
  EXPECT_NEAR(terms.virial(0, 0), 0.4 * 1.0, 1e-14);  // (∂E/∂a)·a with a = (−1, 0, 0)
}

TEST(Energy, SingleAngle) {
  Network net(Eigen::Vector3d(10, 10, 10));
  net.add_particle({5, 5, 5});
  net.add_particle({6, 5, 5});
  net.add_particle({5, 7, 5});
  net.add_angle(0, 1, 2, M_PI / 3, 3.0);
  const EnergyTerms terms = evaluate_energy(make_spring_system(net), net.box().asDiagonal(),
                                            reference_coordinates(net), nullptr);
  EXPECT_NEAR(terms.energy, 0.5 * 3.0 * (M_PI / 6) * (M_PI / 6), 1e-15);
}

TEST(Energy, GradientMatchesCentralDifferences) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const State s = random_state(seed);
    Eigen::VectorXd fd(s.x.size());
    for (Eigen::Index c = 0; c < s.x.size(); ++c) {
      Eigen::VectorXd plus = s.x, minus = s.x;
      plus[c] += kStep;
      minus[c] -= kStep;
      fd[c] = (energy(s, s.box, plus) - energy(s, s.box, minus)) / (2 * kStep);
    }
    EXPECT_TRUE(close_relative(gradient(s, s.x), fd, kFiniteDifferenceTolerance)) << seed;
  }
}

TEST(Energy, HessianTimesVectorMatchesDifferenceOfGradients) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const State s = random_state(seed);
    const Eigen::SparseMatrix<double> h = energy_hessian(s.system, s.box, s.x);
    ASSERT_EQ(h.rows(), s.x.size());
    // Symmetric up to the round-off of the angle Hessian's sums.
    const Eigen::MatrixXd dense(h);
    EXPECT_TRUE(close_relative(dense, Eigen::MatrixXd(dense.transpose()), 1e-14));
    Uniform uniform(seed + 7);
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd v(s.x.size());
      for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = uniform(-1, 1);
      v.normalize();  // so that kStep is the length of the step, as the error estimate assumes
      const Eigen::VectorXd fd =
          (gradient(s, s.x + kStep * v) - gradient(s, s.x - kStep * v)) / (2 * kStep);
      EXPECT_TRUE(close_relative(Eigen::VectorXd(h * v), fd, kFiniteDifferenceTolerance)) << seed;
    }
  }
}

// The virial is ∂E/∂F at F = I for the affine map x → F·x, B → F·B of particles and box.
TEST(Energy, VirialIsTheDerivativeWithRespectToAffineDeformation) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const State s = random_state(seed);
    const Eigen::Matrix3d virial = evaluate_energy(s.system, s.box, s.x, nullptr).virial;
    Eigen::Matrix3d fd;
    for (int alpha = 0; alpha < 3; ++alpha)
      for (int beta = 0; beta < 3; ++beta) {
        Eigen::Matrix3d step = Eigen::Matrix3d::Zero();
        step(alpha, beta) = kStep;
        const Eigen::Matrix3d plus = Eigen::Matrix3d::Identity() + step;
        const Eigen::Matrix3d minus = Eigen::Matrix3d::Identity() - step;
        fd(alpha, beta) = (energy(s, plus * s.box, deform(plus, s.x)) -
                           energy(s, minus * s.box, deform(minus, s.x))) /
                          (2 * kStep);
      }
    EXPECT_TRUE(close_relative(virial, fd, kFiniteDifferenceTolerance)) << seed;
    // Rotation invariance makes it symmetric; the two triangles differ by round-off only.
    EXPECT_TRUE(close_relative(virial, Eigen::Matrix3d(virial.transpose()), 1e-13)) << seed;
  }
}

TEST(Energy, InvariantUnderRotationAndTranslation) {
  const State s = random_state(4);
  Eigen::VectorXd g;
  const double e = evaluate_energy(s.system, s.box, s.x, &g).energy;
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  Eigen::VectorXd g_rotated;
  const double e_rotated =
      evaluate_energy(s.system, rotation * s.box, deform(rotation, s.x), &g_rotated).energy;
  // Round-off only: every arm is rotated with ~ε relative error.
  EXPECT_NEAR(e_rotated, e, 1e-13 * e);
  EXPECT_TRUE(close_relative(g_rotated, deform(rotation, g), 1e-12));

  Eigen::VectorXd shifted = s.x;
  for (Eigen::Index p = 0; p < s.x.size() / 3; ++p)
    shifted.segment<3>(3 * p) += Eigen::Vector3d(0.3, -1.1, 2.0);
  EXPECT_NEAR(energy(s, s.box, shifted), e, 1e-13 * e);
  // No net force: the gradient sums to zero over the particles.
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (Eigen::Index p = 0; p < g.size() / 3; ++p) total += g.segment<3>(3 * p);
  EXPECT_LT(total.norm(), 1e-13 * g.cwiseAbs().maxCoeff() * static_cast<double>(g.size()));
}

}  // namespace
}  // namespace qrl::internal
