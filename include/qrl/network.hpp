#pragma once
// A periodic spring network: an orthogonal periodic box with its origin at 0, particle positions,
// linear springs (bonds) and angular springs. Plain data, independent of how it was made: build one
// by hand, generate a quasi-random lattice (qrl/lattice.hpp) or read a file (qrl/network_io.hpp).
//
// Conventions (conventions §3, §5):
//   bond  (i, j, r0, k):              energy ½·k·(r − r0)², r = |minimum image of x_j − x_i|
//   angle (i, j, k, theta0, kphi):    energy ½·kphi·(θ − θ0)², θ the angle at vertex i between the
//                                     minimum-image arms x_j − x_i and x_k − x_i (radians)
// Units are the caller's: lengths, stiffness per length (bonds), energy per rad² (angles).
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace qrl {

struct Bond {
  int i = 0;
  int j = 0;
  double rest_length = 0.0;
  double stiffness = 0.0;
};

struct AngleSpring {
  int vertex = 0;
  int arm1 = 0;
  int arm2 = 0;
  double rest_angle = 0.0;  // radians
  double stiffness = 0.0;
};

class Network {
 public:
  Network() = default;
  // box: side lengths of the orthogonal periodic cell.
  explicit Network(const Eigen::Vector3d& box) : box_(box) {}

  // Returns the index of the new particle (0, 1, 2, ... in order of addition). The position may
  // lie outside [0, L): only minimum-image separations matter.
  int add_particle(const Eigen::Vector3d& position);
  // A linear spring between particles i and j (0-based, distinct): rest_length > 0 (length),
  // stiffness k in energy/length² (any finite real; the solvers need the network stable).
  void add_bond(int i, int j, double rest_length, double stiffness);
  // An angular spring at `vertex` between the arms to arm1 and arm2 (0-based, all distinct):
  // rest_angle in radians, strictly inside (0, π); stiffness in energy/rad², either sign.
  // Nothing is checked here; validate() (called by every solver and writer) checks everything.
  void add_angle(int vertex, int arm1, int arm2, double rest_angle, double stiffness);

  const Eigen::Vector3d& box() const { return box_; }
  double volume() const { return box_.prod(); }
  int particle_count() const { return static_cast<int>(positions_.size()); }
  const std::vector<Eigen::Vector3d>& positions() const { return positions_; }
  const std::vector<Bond>& bonds() const { return bonds_; }
  const std::vector<AngleSpring>& angles() const { return angles_; }

  // The minimum-image representative of a separation vector (each component in [−L/2, L/2]).
  Eigen::Vector3d minimum_image(const Eigen::Vector3d& delta) const;

  // Reserve storage (a hint; never required).
  void reserve(std::size_t particles, std::size_t bonds, std::size_t angles);

  friend bool operator==(const Network& a, const Network& b);

 private:
  Eigen::Vector3d box_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> positions_;
  std::vector<Bond> bonds_;
  std::vector<AngleSpring> angles_;
};

bool operator==(const Bond& a, const Bond& b);
bool operator==(const AngleSpring& a, const AngleSpring& b);
inline bool operator!=(const Network& a, const Network& b) { return !(a == b); }

// Checks a network for use by the solvers and throws qrl::InvalidInput naming the first problem:
// a non-positive or non-finite box, non-finite positions, indices out of range or repeated within
// one spring, non-positive or non-finite rest lengths, non-finite stiffnesses, a bond longer than
// half the box side (the minimum image would not be unique), a zero current bond or arm length,
// an angle spring whose rest or current angle is within 1e-6 rad of 0 or π (its gradient is
// singular there), duplicate bonds or angle springs.
void validate(const Network& network);

}  // namespace qrl
