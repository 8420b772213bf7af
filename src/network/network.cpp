#include "qrl/network.hpp"

#include <cmath>

namespace qrl {

int Network::add_particle(const Eigen::Vector3d& position) {
  positions_.push_back(position);
  return static_cast<int>(positions_.size()) - 1;
}

void Network::add_bond(int i, int j, double rest_length, double stiffness) {
  bonds_.push_back({i, j, rest_length, stiffness});
}

void Network::add_angle(int vertex, int arm1, int arm2, double rest_angle, double stiffness) {
  angles_.push_back({vertex, arm1, arm2, rest_angle, stiffness});
}

Eigen::Vector3d Network::minimum_image(const Eigen::Vector3d& delta) const {
  Eigen::Vector3d r = delta;
  for (int c = 0; c < 3; ++c) r[c] -= box_[c] * std::nearbyint(r[c] / box_[c]);
  return r;
}

void Network::reserve(std::size_t particles, std::size_t bonds, std::size_t angles) {
  positions_.reserve(particles);
  bonds_.reserve(bonds);
  angles_.reserve(angles);
}

bool operator==(const Bond& a, const Bond& b) {
  return a.i == b.i && a.j == b.j && a.rest_length == b.rest_length && a.stiffness == b.stiffness;
}

bool operator==(const AngleSpring& a, const AngleSpring& b) {
  return a.vertex == b.vertex && a.arm1 == b.arm1 && a.arm2 == b.arm2 &&
         a.rest_angle == b.rest_angle && a.stiffness == b.stiffness;
}

bool operator==(const Network& a, const Network& b) {
  return a.box_ == b.box_ && a.positions_ == b.positions_ && a.bonds_ == b.bonds_ &&
         a.angles_ == b.angles_;
}

}  // namespace qrl
