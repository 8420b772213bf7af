#include "network/network_transform.hpp"

namespace qrl::internal {

Network scaled_network(const Network& network, double length, double stiffness) {
  Network out(network.box() * length);
  out.reserve(network.positions().size(), network.bonds().size(), network.angles().size());
  for (const auto& x : network.positions()) out.add_particle(x * length);
  for (const auto& b : network.bonds()) out.add_bond(b.i, b.j, b.rest_length * length, b.stiffness * stiffness);
  for (const auto& a : network.angles())
    out.add_angle(a.vertex, a.arm1, a.arm2, a.rest_angle, a.stiffness * stiffness * length * length);
  return out;
}

Network with_stiffened_bonds(const Network& network, double factor,
                             const std::function<bool(std::size_t, const Bond&)>& pick) {
  Network out(network.box());
  out.reserve(network.positions().size(), network.bonds().size(), network.angles().size());
  for (const auto& x : network.positions()) out.add_particle(x);
  for (std::size_t k = 0; k < network.bonds().size(); ++k) {
    const Bond& b = network.bonds()[k];
    out.add_bond(b.i, b.j, b.rest_length, pick(k, b) ? b.stiffness * factor : b.stiffness);
  }
  for (const auto& a : network.angles()) out.add_angle(a.vertex, a.arm1, a.arm2, a.rest_angle, a.stiffness);
  return out;
}

Network with_every_nth_bond_stiffened(const Network& network, double factor, std::size_t n) {
  return with_stiffened_bonds(network, factor, [n](std::size_t k, const Bond&) { return k % n == 0; });
}

Network with_stiff_inclusion(const Network& network, double factor, double radius_fraction) {
  const Eigen::Vector3d centre = 0.5 * network.box();
  const double radius = radius_fraction * network.box().minCoeff();
  auto inside = [&](int p) { return (network.positions()[std::size_t(p)] - centre).norm() < radius; };
  return with_stiffened_bonds(network, factor, [&](std::size_t, const Bond& b) { return inside(b.i) && inside(b.j); });
}

}  // namespace qrl::internal
