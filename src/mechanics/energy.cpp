#include "mechanics/energy.hpp"

#include <vector>

#include "mechanics/spring_terms.hpp"

namespace qrl::internal {

// Both functions see a spring through its arms: a bond has one, a = x_j − x_i + B·s; an angle two,
// a = x_arm1 − x_vertex + B·s1 and b = x_arm2 − x_vertex + B·s2. Derivatives with respect to the
// arms are mapped to the particles by that incidence: +1 for the arm's end, −1 for its start.

EnergyTerms evaluate_energy(const SpringSystem& system, const Eigen::Matrix3d& box_matrix,
                            const Eigen::VectorXd& x, Eigen::VectorXd* gradient) {
  EnergyTerms terms;
  if (gradient != nullptr) gradient->setZero(3 * system.particles);
  for (const PeriodicBond& bond : system.bonds) {
    const Eigen::Vector3d a = arm(x, box_matrix, bond.i, bond.j, bond.shift);
    const double r = length(a);
    const double stretch = r - bond.rest_length;
    terms.energy += 0.5 * bond.stiffness * stretch * stretch;
    const Eigen::Vector3d force = bond.stiffness * stretch * (a / r);  // ∂E/∂a
    terms.virial += force * a.transpose();
    if (gradient != nullptr) {
      gradient->segment<3>(3 * bond.j) += force;
      gradient->segment<3>(3 * bond.i) -= force;
    }
  }
  for (const PeriodicAngle& spring : system.angles) {
    const Eigen::Vector3d a = arm(x, box_matrix, spring.vertex, spring.arm1, spring.shift1);
    const Eigen::Vector3d b = arm(x, box_matrix, spring.vertex, spring.arm2, spring.shift2);
    const double bend = angle(a, b) - spring.rest_angle;
    terms.energy += 0.5 * spring.stiffness * bend * bend;
    const Vector6d force = spring.stiffness * bend * angle_gradient(a, b);  // ∂E/∂(a, b)
    terms.virial += force.head<3>() * a.transpose() + force.tail<3>() * b.transpose();
    if (gradient != nullptr) {
      gradient->segment<3>(3 * spring.arm1) += force.head<3>();
      gradient->segment<3>(3 * spring.arm2) += force.tail<3>();
      gradient->segment<3>(3 * spring.vertex) -= force.head<3>() + force.tail<3>();
    }
  }
  return terms;
}

Eigen::SparseMatrix<double> energy_hessian(const SpringSystem& system,
                                           const Eigen::Matrix3d& box_matrix,
                                           const Eigen::VectorXd& x) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(36 * system.bonds.size() + 81 * system.angles.size());
  const auto add_block = [&triplets](int p, int q, const Eigen::Matrix3d& block) {
    for (int beta = 0; beta < 3; ++beta)
      for (int alpha = 0; alpha < 3; ++alpha)
        triplets.emplace_back(3 * p + alpha, 3 * q + beta, block(alpha, beta));
  };

  for (const PeriodicBond& bond : system.bonds) {
    const Eigen::Vector3d a = arm(x, box_matrix, bond.i, bond.j, bond.shift);
    const Eigen::Vector3d n = length_gradient(a);
    // ∂²E/∂a² = k·(n nᵀ + (r − r0)·∂²r/∂a²)
    const Eigen::Matrix3d k_aa =
        bond.stiffness * (n * n.transpose() + (length(a) - bond.rest_length) * length_hessian(a));
    add_block(bond.i, bond.i, k_aa);
    add_block(bond.j, bond.j, k_aa);
    add_block(bond.i, bond.j, -k_aa);
    add_block(bond.j, bond.i, -k_aa);
  }

  for (const PeriodicAngle& spring : system.angles) {
    const Eigen::Vector3d a = arm(x, box_matrix, spring.vertex, spring.arm1, spring.shift1);
    const Eigen::Vector3d b = arm(x, box_matrix, spring.vertex, spring.arm2, spring.shift2);
    const Vector6d g = angle_gradient(a, b);
    // ∂²E/∂(a, b)² = k·(g gᵀ + (θ − θ0)·∂²θ/∂(a, b)²)
    const Matrix6d k_arms =
        spring.stiffness *
        (g * g.transpose() + (angle(a, b) - spring.rest_angle) * angle_hessian(a, b));
    const int particle[3] = {spring.vertex, spring.arm1, spring.arm2};
    // ∂a/∂x_p and ∂b/∂x_p (times I) for p = vertex, arm1, arm2.
    const double da[3] = {-1, 1, 0};
    const double db[3] = {-1, 0, 1};
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q)
        add_block(particle[p], particle[q],
                  da[p] * da[q] * k_arms.topLeftCorner<3, 3>() +
                      da[p] * db[q] * k_arms.topRightCorner<3, 3>() +
                      db[p] * da[q] * k_arms.bottomLeftCorner<3, 3>() +
                      db[p] * db[q] * k_arms.bottomRightCorner<3, 3>());
  }

  Eigen::SparseMatrix<double> hessian(3 * system.particles, 3 * system.particles);
  hessian.setFromTriplets(triplets.begin(), triplets.end());
  return hessian;
}

}  // namespace qrl::internal
