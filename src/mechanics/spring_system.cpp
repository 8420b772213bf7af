#include "mechanics/spring_system.hpp"

#include <cmath>

namespace qrl::internal {

namespace {

// The integer image vector s with x_to − x_from + diag(L)·s the minimum image. nearbyint, as in
// Network::minimum_image, so both agree on which image a separation of exactly L/2 takes.
Eigen::Vector3d image_shift(const Network& network, int from, int to) {
  const Eigen::Vector3d delta = network.positions()[to] - network.positions()[from];
  Eigen::Vector3d shift;
  for (int c = 0; c < 3; ++c) shift[c] = -std::nearbyint(delta[c] / network.box()[c]);
  return shift;
}

}  // namespace

SpringSystem make_spring_system(const Network& network) {
  SpringSystem system;
  system.box = network.box();
  system.particles = network.particle_count();
  system.positions = reference_coordinates(network);
  system.bonds.reserve(network.bonds().size());
  for (const Bond& b : network.bonds())
    system.bonds.push_back({b.i, b.j, image_shift(network, b.i, b.j), b.rest_length, b.stiffness});
  system.angles.reserve(network.angles().size());
  for (const AngleSpring& a : network.angles())
    system.angles.push_back({a.vertex, a.arm1, a.arm2, image_shift(network, a.vertex, a.arm1),
                             image_shift(network, a.vertex, a.arm2), a.rest_angle, a.stiffness});
  return system;
}

Eigen::VectorXd reference_coordinates(const Network& network) {
  Eigen::VectorXd x(3 * network.particle_count());
  for (int p = 0; p < network.particle_count(); ++p) x.segment<3>(3 * p) = network.positions()[p];
  return x;
}

}  // namespace qrl::internal
