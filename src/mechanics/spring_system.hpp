#pragma once
// The network in the form the mechanics works on: each spring arm carries the periodic image
// shift that its minimum image had in the reference box, so the same arm can be evaluated in a
// strained (possibly sheared) box: arm = x_j − x_i + B·shift with B the box matrix (columns = box
// vectors; B = diag(L) at the reference, (I + ε)·diag(L) under the affine strain ε).
#include <Eigen/Core>
#include <vector>

#include "qrl/network.hpp"

namespace qrl::internal {

struct PeriodicBond {
  int i, j;
  Eigen::Vector3d shift;  // integer image counts, stored as doubles
  double rest_length, stiffness;
};

struct PeriodicAngle {
  int vertex, arm1, arm2;
  Eigen::Vector3d shift1, shift2;  // image shifts of the arms vertex→arm1 and vertex→arm2
  double rest_angle, stiffness;
};

struct SpringSystem {
  Eigen::Vector3d box = Eigen::Vector3d::Zero();
  int particles = 0;
  std::vector<PeriodicBond> bonds;
  std::vector<PeriodicAngle> angles;  // empty when the network has no angle springs
};

// Image shifts from the reference minimum image.
SpringSystem make_spring_system(const Network& network);

// Reference positions as one vector (x0, y0, z0, x1, ...).
Eigen::VectorXd reference_coordinates(const Network& network);

}  // namespace qrl::internal
