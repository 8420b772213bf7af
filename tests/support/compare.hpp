#pragma once
// How the tests compare two stiffness matrices.
#include "qrl/elasticity.hpp"

namespace qrl::test {

// max|a − b| / max|b|: the error of a against the reference b, relative to b's largest entry (the
// measure of every accuracy promise of qrl: StaticOptions in qrl/stiffness.hpp).
inline double relative_difference(const Matrix6d& a, const Matrix6d& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace qrl::test
