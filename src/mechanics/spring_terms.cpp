#include "mechanics/spring_terms.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace qrl::internal {

double length(const Eigen::Vector3d& a) { return a.norm(); }

Eigen::Vector3d length_gradient(const Eigen::Vector3d& a) { return a / a.norm(); }

Eigen::Matrix3d length_hessian(const Eigen::Vector3d& a) {
  const double r = a.norm();
  const Eigen::Vector3d n = a / r;
  return (Eigen::Matrix3d::Identity() - n * n.transpose()) / r;
}

// atan2 rather than acos(â·b̂): acos loses half the digits near 0 and π (an angle of 1e-9 rad
// has cos θ = 1 − 5e-19, which is 1 in double precision), atan2 keeps full relative accuracy.
double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

namespace {

// The frame both derivatives are written in: unit arms â, b̂, the unit normal n = â×b̂/sin θ of
// their plane and cos θ, sin θ. In it ∂θ/∂a = (cos θ·â − b̂)/(|a| sin θ) = (â×n)/|a| and
// ∂θ/∂b = (cos θ·b̂ − â)/(|b| sin θ) = (n×b̂)/|b|: in the plane, perpendicular to the arm, pointing
// away from the other arm.
struct AngleFrame {
  double ra, rb, cos_theta, sin_theta;
  Eigen::Vector3d a_hat, b_hat, normal, pa, pb;  // pa = â×n, pb = n×b̂ (unit vectors)

  AngleFrame(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
      : ra(a.norm()), rb(b.norm()), a_hat(a / ra), b_hat(b / rb) {
    const Eigen::Vector3d cross = a_hat.cross(b_hat);
    sin_theta = cross.norm();
    cos_theta = a_hat.dot(b_hat);
    normal = cross / sin_theta;
    pa = a_hat.cross(normal);
    pb = normal.cross(b_hat);
  }
};

}  // namespace

Vector6d angle_gradient(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const AngleFrame f(a, b);
  Vector6d g;
  g << f.pa / f.ra, f.pb / f.rb;
  return g;
}

// Derivation, in the frame above. In-plane, θ = φ_b − φ_a with φ the polar angles of the arms in
// their plane, so the in-plane mixed block ∂²θ/∂a∂b vanishes and ∂²θ/∂a² is minus the Hessian of
// a polar angle, −(â·paᵀ + pa·âᵀ)/|a|². Out of the plane, tilting a by α·|a|·n and b by β·|b|·n
// changes cos θ to cos θ·(1 − α²/2 − β²/2) + αβ, hence θ by (cos θ/sin θ)·(α² + β²)/2 − αβ/sin θ
// to second order. Mixed in-plane/out-of-plane terms vanish by the reflection symmetry about the
// plane. Together:
//   ∂²θ/∂a²  = [cot θ·n nᵀ − (â·paᵀ + pa·âᵀ)]/|a|²
//   ∂²θ/∂b²  = [cot θ·n nᵀ − (b̂·pbᵀ + pb·b̂ᵀ)]/|b|²
//   ∂²θ/∂a∂b = −n nᵀ/(|a|·|b|·sin θ)
Matrix6d angle_hessian(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const AngleFrame f(a, b);
  const Eigen::Matrix3d nn = f.normal * f.normal.transpose();
  const double cot = f.cos_theta / f.sin_theta;
  Matrix6d h;
  h.topLeftCorner<3, 3>() =
      (cot * nn - f.a_hat * f.pa.transpose() - f.pa * f.a_hat.transpose()) / (f.ra * f.ra);
  h.bottomRightCorner<3, 3>() =
      (cot * nn - f.b_hat * f.pb.transpose() - f.pb * f.b_hat.transpose()) / (f.rb * f.rb);
  h.topRightCorner<3, 3>() = -nn / (f.ra * f.rb * f.sin_theta);
  h.bottomLeftCorner<3, 3>() = h.topRightCorner<3, 3>();
  return h;
}

}  // namespace qrl::internal
