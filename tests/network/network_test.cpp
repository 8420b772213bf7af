// Network basics and qrl::validate: one test per rule, each checking that the message names the
// offending item and what is allowed.
#include "qrl/network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>

#include "qrl/error.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Four particles in a 10³ box: a right angle at particle 0 and a bond across the x boundary.
qrl::Network small_network() {
  qrl::Network network(Eigen::Vector3d(10.0, 10.0, 10.0));
  network.add_particle({1.0, 1.0, 1.0});
  network.add_particle({2.0, 1.0, 1.0});
  network.add_particle({1.0, 2.0, 1.0});
  network.add_particle({9.5, 1.0, 1.0});
  network.add_bond(0, 1, 1.0, 1.0);
  network.add_bond(0, 2, 1.0, 1.0);
  network.add_bond(1, 2, std::sqrt(2.0), 1.0 / std::sqrt(2.0));
  network.add_bond(3, 0, 1.5, 2.0 / 3.0);
  network.add_angle(0, 1, 2, kPi / 2, 0.5);
  return network;
}

std::string validation_error(const qrl::Network& network) {
  try {
    qrl::validate(network);
  } catch (const qrl::InvalidInput& error) {
    return error.what();
  }
  return "";
}

// The network must be refused with a message containing every one of `parts`.
void expect_refused(const qrl::Network& network, std::initializer_list<const char*> parts) {
  const std::string message = validation_error(network);
  ASSERT_FALSE(message.empty()) << "the network was accepted";
  for (const char* part : parts) {
    EXPECT_NE(message.find(part), std::string::npos)
        << "message '" << message << "' lacks '" << part << "'";
  }
}

qrl::Network with_bond(qrl::Bond bond) {
  qrl::Network network = small_network();
  network.add_bond(bond.i, bond.j, bond.rest_length, bond.stiffness);
  return network;
}

qrl::Network with_angle(qrl::AngleSpring angle) {
  qrl::Network network = small_network();
  network.add_angle(angle.vertex, angle.arm1, angle.arm2, angle.rest_angle, angle.stiffness);
  return network;
}

qrl::Network with_box(const Eigen::Vector3d& box) {
  const qrl::Network source = small_network();
  qrl::Network network(box);
  for (const Eigen::Vector3d& x : source.positions()) network.add_particle(x);
  return network;
}

TEST(Network, AddReturnsIndicesAndStoresSprings) {
  qrl::Network network(Eigen::Vector3d(4.0, 5.0, 6.0));
  EXPECT_EQ(network.add_particle({0.0, 0.0, 0.0}), 0);
  EXPECT_EQ(network.add_particle({1.0, 0.0, 0.0}), 1);
  network.add_bond(0, 1, 1.0, 2.0);
  network.add_angle(0, 1, 1, 0.5, 3.0);
  EXPECT_EQ(network.particle_count(), 2);
  EXPECT_DOUBLE_EQ(network.volume(), 120.0);
  ASSERT_EQ(network.bonds().size(), 1u);
  EXPECT_EQ(network.bonds()[0], (qrl::Bond{0, 1, 1.0, 2.0}));
  ASSERT_EQ(network.angles().size(), 1u);
  EXPECT_EQ(network.angles()[0], (qrl::AngleSpring{0, 1, 1, 0.5, 3.0}));
}

TEST(Network, MinimumImageFoldsEachComponentIntoHalfTheBox) {
  const qrl::Network network(Eigen::Vector3d(10.0, 4.0, 2.0));
  const Eigen::Vector3d r = network.minimum_image({8.5, -3.0, 0.5});
  EXPECT_DOUBLE_EQ(r.x(), -1.5);
  EXPECT_DOUBLE_EQ(r.y(), 1.0);
  EXPECT_DOUBLE_EQ(r.z(), 0.5);
}

TEST(Network, EqualityComparesEverything) {
  const qrl::Network a = small_network();
  EXPECT_EQ(a, small_network());
  qrl::Network b = small_network();
  b.add_angle(1, 0, 2, kPi / 4, 0.5);
  EXPECT_NE(a, b);
  EXPECT_NE(a, with_box({10.0, 10.0, 11.0}));
}

TEST(Validate, AcceptsAValidNetwork) {
  EXPECT_NO_THROW(qrl::validate(small_network()));
  EXPECT_NO_THROW(qrl::validate(qrl::Network(Eigen::Vector3d(1.0, 1.0, 1.0))));
}

TEST(Validate, AcceptsNegativeAndZeroStiffness) {
  qrl::Network network = small_network();
  network.add_bond(1, 3, 2.5, -1.0);
  network.add_angle(1, 0, 2, kPi / 4, 0.0);
  EXPECT_NO_THROW(qrl::validate(network));
}

TEST(Validate, AcceptsALargeNetworkWithoutDuplicates) {
  // Simple cubic, 20³ particles, three bonds each: exercises the duplicate search at scale.
  constexpr int n = 20;
  qrl::Network network(Eigen::Vector3d::Constant(n));
  const auto index = [](int x, int y, int z) { return ((x % n) * n + y % n) * n + z % n; };
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) network.add_particle({1.0 * x, 1.0 * y, 1.0 * z});
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) {
        network.add_bond(index(x, y, z), index(x + 1, y, z), 1.0, 1.0);
        network.add_bond(index(x, y, z), index(x, y + 1, z), 1.0, 1.0);
        network.add_bond(index(x, y, z), index(x, y, z + 1), 1.0, 1.0);
      }
  EXPECT_NO_THROW(qrl::validate(network));
  network.add_bond(index(7, 3, 4), index(7, 3, 3), 1.0, 1.0);
  expect_refused(network, {"bond 24000:", "like bond"});
}

TEST(Validate, RefusesNonPositiveOrNonFiniteBox) {
  expect_refused(with_box({0.0, 10.0, 10.0}), {"box", "Lx = 0", "finite side > 0"});
  expect_refused(with_box({10.0, -1.0, 10.0}), {"box", "Ly = -1"});
  expect_refused(with_box({10.0, 10.0, kNaN}), {"box", "Lz = nan"});
  expect_refused(with_box({kInf, 10.0, 10.0}), {"box", "Lx = inf"});
}

TEST(Validate, RefusesNonFinitePositions) {
  qrl::Network network = small_network();
  network.add_particle({1.0, kNaN, 1.0});
  expect_refused(network, {"particle 4:", "(1, nan, 1)", "finite coordinates"});
  qrl::Network infinite = small_network();
  infinite.add_particle({-kInf, 1.0, 1.0});
  expect_refused(infinite, {"particle 4:", "-inf"});
}

TEST(Validate, RefusesBondIndexOutOfRange) {
  qrl::Network network = small_network();
  network.add_bond(0, 40, 1.0, 1.0);
  EXPECT_EQ(validation_error(network),
            "bond 4: index j = 40 is out of range: allowed is 0 <= j < 4 (particles)");
  expect_refused(with_bond({-1, 0, 1.0, 1.0}), {"bond 4:", "index i = -1", "0 <= i < 4"});
}

TEST(Validate, RefusesBondOfAParticleWithItself) {
  expect_refused(with_bond({2, 2, 1.0, 1.0}), {"bond 4:", "i = j = 2", "two different"});
}

TEST(Validate, RefusesNonPositiveOrNonFiniteRestLength) {
  expect_refused(with_bond({1, 3, 0.0, 1.0}), {"bond 4:", "r0 = 0", "finite r0 > 0"});
  expect_refused(with_bond({1, 3, -2.5, 1.0}), {"bond 4:", "r0 = -2.5"});
  expect_refused(with_bond({1, 3, kNaN, 1.0}), {"bond 4:", "r0 = nan"});
}

TEST(Validate, RefusesNonFiniteBondStiffness) {
  expect_refused(with_bond({1, 3, 2.5, kInf}), {"bond 4:", "k = inf", "finite k"});
  expect_refused(with_bond({1, 3, 2.5, kNaN}), {"bond 4:", "k = nan"});
}

TEST(Validate, RefusesBondsOfHalfTheBoxOrLonger) {
  // Rest length: exactly half the box is already ambiguous.
  expect_refused(with_bond({1, 3, 5.0, 1.0}),
                 {"bond 4:", "rest length r0 = 5", "half the smallest box side (5)", "twice"});
  // Current length: particles 0 and (5.5, 5, 1) are 6.02 apart although the rest length is 1.
  qrl::Network network = small_network();
  network.add_particle({5.5, 5.0, 1.0});
  network.add_bond(0, 4, 1.0, 1.0);
  expect_refused(network, {"bond 4:", "current length = 6.02", "not below half"});
  // The smallest side counts: a 3-wide box allows bonds < 1.5 only.
  qrl::Network flat(Eigen::Vector3d(10.0, 10.0, 3.0));
  flat.add_particle({0.0, 0.0, 0.0});
  flat.add_particle({1.6, 0.0, 0.0});
  flat.add_bond(0, 1, 1.6, 1.0);
  expect_refused(flat, {"bond 0:", "r0 = 1.6", "(1.5)"});
}

TEST(Validate, RefusesBondBetweenCoincidentParticles) {
  qrl::Network network = small_network();
  network.add_particle({1.0, 1.0, 11.0});  // particle 0's periodic image
  network.add_bond(0, 4, 1.0, 1.0);
  expect_refused(network, {"bond 4:", "same position", "current length > 0"});
}

TEST(Validate, RefusesAngleIndexOutOfRange) {
  expect_refused(with_angle({4, 1, 2, 1.0, 1.0}), {"angle 1:", "vertex = 4", "0 <= vertex < 4"});
  expect_refused(with_angle({0, -3, 2, 1.0, 1.0}), {"angle 1:", "arm1 = -3", "0 <= arm1 < 4"});
  expect_refused(with_angle({0, 1, 7, 1.0, 1.0}), {"angle 1:", "arm2 = 7", "0 <= arm2 < 4"});
}

TEST(Validate, RefusesAngleWithARepeatedParticle) {
  for (const qrl::AngleSpring& angle :
       {qrl::AngleSpring{1, 1, 2, 1.0, 1.0}, qrl::AngleSpring{2, 1, 2, 1.0, 1.0},
        qrl::AngleSpring{0, 2, 2, 1.0, 1.0}}) {
    expect_refused(with_angle(angle), {"angle 1:", "repeat a particle", "three different"});
  }
}

TEST(Validate, RefusesRestAngleOutsideTheOpenIntervalZeroPi) {
  for (double theta0 : {kNaN, kInf, -0.5, 0.0, 0.5e-6, kPi - 0.5e-6, kPi, 3.5}) {
    expect_refused(with_angle({1, 0, 2, theta0, 1.0}),
                   {"angle 1:", "rest angle theta0", "1e-6 < theta0 < pi - 1e-6"});
  }
  EXPECT_NO_THROW(qrl::validate(with_angle({1, 0, 2, 2e-6, 1.0})));
  EXPECT_NO_THROW(qrl::validate(with_angle({1, 0, 2, kPi - 2e-6, 1.0})));
}

TEST(Validate, RefusesNonFiniteAngleStiffness) {
  expect_refused(with_angle({1, 0, 2, 1.0, kNaN}), {"angle 1:", "kphi = nan", "finite kphi"});
}

TEST(Validate, RefusesAngleArmOfHalfTheBoxOrLonger) {
  qrl::Network network = small_network();
  network.add_particle({6.0, 1.0, 1.0});  // 5 from particle 0
  network.add_angle(0, 1, 4, 1.0, 1.0);
  expect_refused(network, {"angle 1:", "length of arm 2 = 5", "not below half"});
}

TEST(Validate, RefusesDegenerateCurrentAngles) {
  // Particle 3 sits at (−0.5, 1, 1) seen from particle 0: opposite particle 1, a straight angle.
  expect_refused(with_angle({0, 1, 3, kPi / 2, 1.0}),
                 {"angle 1:", "current angle 3.14159", "singular"});
  qrl::Network coincident = small_network();
  coincident.add_particle({1.0, 1.0, 1.0});
  coincident.add_angle(0, 1, 4, 1.0, 1.0);
  expect_refused(coincident, {"angle 1:", "position of the vertex", "length > 0"});
}

TEST(Validate, RefusesDuplicateBondsWhicheverTheOrder) {
  qrl::Network network = small_network();
  network.add_bond(2, 0, 1.0, 1.0);  // bond 4 repeats bond 1 = (0, 2)
  network.add_bond(1, 0, 1.0, 1.0);  // bond 5 repeats bond 0, later in input
  EXPECT_EQ(validation_error(network),
            "bond 4: joins particles 0 and 2 like bond 1: allowed is one bond per pair");
}

TEST(Validate, ReportsTheFirstRepeatOfABondUsedThreeTimes) {
  qrl::Network network = small_network();
  network.add_bond(3, 0, 1.5, 1.0);
  network.add_bond(0, 3, 1.5, 1.0);
  expect_refused(network, {"bond 4: joins particles 0 and 3 like bond 3:"});
}

TEST(Validate, RefusesDuplicateAngles) {
  expect_refused(with_angle({0, 2, 1, kPi / 2, 1.0}),
                 {"angle 1:", "vertex 0", "repeats angle 0", "one angle spring per vertex"});
  // The same arms at another vertex are a different angle.
  EXPECT_NO_THROW(qrl::validate(with_angle({1, 0, 2, kPi / 4, 1.0})));
}

TEST(Validate, ReportsTheFirstProblemInOrder) {
  qrl::Network network = small_network();
  network.add_bond(1, 1, 1.0, 1.0);
  network.add_bond(0, 9, 1.0, 1.0);
  network.add_angle(0, 0, 0, 1.0, 1.0);
  expect_refused(network, {"bond 4:"});
}

}  // namespace
