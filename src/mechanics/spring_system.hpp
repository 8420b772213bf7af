#pragma once
// The network in the form the mechanics works on: each spring arm carries the periodic image
// shift that its minimum image had in the reference box, so the same arm can be evaluated in a
// strained (possibly sheared) box: arm = x_j − x_i + B·shift with B the box matrix (columns = box
// vectors; B = diag(L) at the reference, (I + ε)·diag(L) under the affine strain ε).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "qrl/network.hpp"

namespace qrl::internal {

// The periodic image counts of an arm, as 16-bit integers: a bond then takes 32 bytes instead
// of 48 (N = 60: 17 M bonds, 275 MB less). make_spring_system refuses counts beyond ±32767 (positions
// more than that many boxes from their images).
struct ImageShift {
  std::int16_t count[3] = {0, 0, 0};
  Eigen::Vector3d vector() const {
    return {static_cast<double>(count[0]), static_cast<double>(count[1]), static_cast<double>(count[2])};
  }
};

struct PeriodicBond {
  int i, j;
  ImageShift shift;
  double rest_length, stiffness;
};

struct PeriodicAngle {
  int vertex, arm1, arm2;
  ImageShift shift1, shift2;  // image shifts of the arms vertex→arm1 and vertex→arm2
  double rest_angle, stiffness;
};

struct SpringSystem {
  Eigen::Vector3d box = Eigen::Vector3d::Zero();
  int particles = 0;
  // Reference coordinates (x0, y0, z0, x1, ...), = reference_coordinates(network): the state the
  // linear response (linear_response.hpp) expands about.
  Eigen::VectorXd positions;
  std::vector<PeriodicBond> bonds;
  std::vector<PeriodicAngle> angles;  // empty when the network has no angle springs
};

// Image shifts from the reference minimum image, rounded as Network::minimum_image rounds (so a
// bond exactly at half the box side gets the same image there and here). Expects a network that
// passed validate(): indices in range and distinct within each spring.
SpringSystem make_spring_system(const Network& network);

// Units for the numerics: powers of two near the system's typical length and its largest
// stiffness, so that dividing by them is exact and the solvers see numbers near 1 whatever the
// user's units (a network scaled by 2^k in length or stiffness then gives bit-identical results,
// scaled back, and 1e±300 neither overflows nor underflows in squares and sums).
//   length:    2^⌊log2⌋ of the mean bond rest length (of the box side / ∛particles without bonds);
//   stiffness: 2^⌊log2⌋ of the largest |k| of a bond, or of an angle spring divided by length²
//              (an angle spring's k is an energy, a bond's an energy per length²).
// C in the user's units is C in these units times stiffness/length.
struct UnitScale {
  double length = 1.0;
  double stiffness = 1.0;  // energy per length², as a bond's k
};
UnitScale natural_units(const SpringSystem& system);
// The power of two at or below |x| (1 for 0 or non-finite x): the units' rounding, which keeps the
// change of units exact.
double power_of_two(double x);
// Expresses the system in `unit`: lengths / unit.length, bond k / unit.stiffness, angle k /
// (unit.stiffness·unit.length²).
void rescale(SpringSystem& system, const UnitScale& unit);

// Whether any bond or angle spring has k < 0 (then the energy is not a sum of squares and H's
// positive definiteness must be proven, not assumed).
bool has_negative_stiffness(const SpringSystem& system);

// max|k| / median|k| over the springs, for a system in natural_units (where an angle spring's k
// compares with a bond's); 1 without springs, +inf when the median is 0. Assembling H rounds each
// 3×3 block to ε of its largest spring, which perturbs the soft springs beside a stiff one by
// ≈ ε·contrast of their own size.
double stiffness_contrast(const SpringSystem& system);

// Reference positions as one vector (x0, y0, z0, x1, ...).
Eigen::VectorXd reference_coordinates(const Network& network);

// The arm from particle `from` to particle `to` in coordinates x and box matrix B:
// x_to − x_from + B·shift.
inline Eigen::Vector3d arm(const Eigen::VectorXd& x, const Eigen::Matrix3d& box_matrix, int from,
                           int to, const ImageShift& shift) {
  return x.segment<3>(3 * to) - x.segment<3>(3 * from) + box_matrix * shift.vector();
}

}  // namespace qrl::internal
