#include "mechanics/spring_system.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "qrl/error.hpp"

#include "mechanics/random_network.hpp"

namespace qrl::internal {
namespace {

TEST(SpringSystem, ReferenceArmsAreTheMinimumImages) {
  const Network net = qrl::test::random_network({});
  const SpringSystem system = make_spring_system(net);
  ASSERT_EQ(system.particles, net.particle_count());
  ASSERT_EQ(system.bonds.size(), net.bonds().size());
  ASSERT_EQ(system.angles.size(), net.angles().size());
  EXPECT_EQ(system.positions, reference_coordinates(net));
  EXPECT_EQ(system.box, net.box());
  const Eigen::Matrix3d box = net.box().asDiagonal();
  const auto& x = net.positions();
  int crossing = 0;
  for (const PeriodicBond& b : system.bonds) {
    // Same rounding as Network::minimum_image, so equal to the last bit.
    EXPECT_EQ(arm(system.positions, box, b.i, b.j, b.shift), net.minimum_image(x[b.j] - x[b.i]));
    crossing += b.shift.vector().any() ? 1 : 0;
  }
  EXPECT_GT(crossing, 0);  // the test network does wrap around the box
  for (const PeriodicAngle& s : system.angles) {
    EXPECT_EQ(arm(system.positions, box, s.vertex, s.arm1, s.shift1),
              net.minimum_image(x[s.arm1] - x[s.vertex]));
    EXPECT_EQ(arm(system.positions, box, s.vertex, s.arm2, s.shift2),
              net.minimum_image(x[s.arm2] - x[s.vertex]));
  }
}

TEST(SpringSystem, ShiftOfABondThroughTheBoundary) {
  Network net(Eigen::Vector3d(4, 5, 6));
  net.add_particle({0.2, 4.9, 3.0});
  net.add_particle({3.9, 0.1, 3.5});
  net.add_bond(0, 1, 1.0, 1.0);
  const SpringSystem system = make_spring_system(net);
  EXPECT_EQ(system.bonds[0].shift.vector(), Eigen::Vector3d(-1, 1, 0));
  const Eigen::Vector3d a =
      arm(system.positions, net.box().asDiagonal(), 0, 1, system.bonds[0].shift);
  EXPECT_NEAR((a - Eigen::Vector3d(-0.3, 0.2, 0.5)).norm(), 0.0, 1e-15);
}

// Image counts are stored in 16 bits: positions given unwrapped by more boxes than that are
// refused, naming the bond, not wrapped around to a wrong image.
TEST(SpringSystem, RefusesImageCountsBeyondSixteenBits) {
  for (const double boxes : {32767.0, 32768.0}) {
    Network net(Eigen::Vector3d(4, 5, 6));
    net.add_particle({0.2, 1.0, 1.0});
    net.add_particle({0.2 + 4.0 * boxes + 0.5, 1.0, 1.0});
    net.add_bond(0, 1, 0.5, 1.0);
    if (boxes <= 32767) {
      EXPECT_EQ(make_spring_system(net).bonds[0].shift.vector(), Eigen::Vector3d(-boxes, 0, 0));
      continue;
    }
    try {
      make_spring_system(net);
      ADD_FAILURE() << "accepted an image count of " << boxes;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("bond 0"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("32767 box lengths"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace qrl::internal
