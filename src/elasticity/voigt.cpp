#include <Eigen/Core>

#include "qrl/elasticity.hpp"

namespace qrl {

Vector6d strain_to_voigt(const Eigen::Matrix3d& e) {
  Vector6d v;
  v << e(0, 0), e(1, 1), e(2, 2), e(1, 2) + e(2, 1), e(0, 2) + e(2, 0), e(0, 1) + e(1, 0);
  return v;
}

Vector6d stress_to_voigt(const Eigen::Matrix3d& s) {
  Vector6d v;
  v << s(0, 0), s(1, 1), s(2, 2), 0.5 * (s(1, 2) + s(2, 1)), 0.5 * (s(0, 2) + s(2, 0)),
      0.5 * (s(0, 1) + s(1, 0));
  return v;
}

Eigen::Matrix3d voigt_to_strain(const Vector6d& e) {
  Eigen::Matrix3d t;
  t << e[0], 0.5 * e[5], 0.5 * e[4],  //
      0.5 * e[5], e[1], 0.5 * e[3],   //
      0.5 * e[4], 0.5 * e[3], e[2];
  return t;
}

Eigen::Matrix3d voigt_to_stress(const Vector6d& s) {
  Eigen::Matrix3d t;
  t << s[0], s[5], s[4],  //
      s[5], s[1], s[3],   //
      s[4], s[3], s[2];
  return t;
}

}  // namespace qrl
