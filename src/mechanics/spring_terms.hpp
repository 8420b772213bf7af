#pragma once
// One spring at a time: value, gradient and Hessian of a bond length and of a bond angle, as
// functions of their arm vectors. Valid in any state, not only at rest.
#include <Eigen/Core>

namespace qrl::internal {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Length r = |a|: gradient a/r, Hessian (I − n nᵀ)/r.
double length(const Eigen::Vector3d& a);
Eigen::Vector3d length_gradient(const Eigen::Vector3d& a);
Eigen::Matrix3d length_hessian(const Eigen::Vector3d& a);

// Angle θ between arms a and b, in [0, π], computed as atan2(|a×b|, a·b) (accurate everywhere).
double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
// ∂θ/∂(a, b) stacked (6). Singular where sin θ = 0; callers keep away from θ = 0, π (validate()
// refuses angle springs within 1e-6 rad of them).
Vector6d angle_gradient(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
// ∂²θ/∂(a, b)² (6×6, symmetric).
Matrix6d angle_hessian(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace qrl::internal
