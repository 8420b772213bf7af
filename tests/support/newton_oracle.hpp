#pragma once
// An independent route to C for the tests: apply a finite homogeneous strain to the box and the
// particles, relax the full nonlinear energy by Newton iterations (exact Hessian, Eigen's
// simplicial LDLᵀ — neither the linear-response assembly nor CHOLMOD), and take central
// differences of the energy-conjugate stress.
#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <stdexcept>

#include "mechanics/energy.hpp"
#include "mechanics/spring_system.hpp"
#include "qrl/elasticity.hpp"
#include "qrl/network.hpp"

namespace qrl::testing {

// F = I + ε for a Voigt strain with engineering shear.
inline Eigen::Matrix3d deformation(const Eigen::Matrix<double, 6, 1>& e) {
  Eigen::Matrix3d eps;
  eps << e(0), e(5) / 2, e(4) / 2, e(5) / 2, e(1), e(3) / 2, e(4) / 2, e(3) / 2, e(2);
  return Eigen::Matrix3d::Identity() + eps;
}

// ∂W/∂e_I of the relaxed energy W at strain e (W in energy units, not per volume).
inline Eigen::Matrix<double, 6, 1> relaxed_stress(const internal::SpringSystem& system,
                                                   const Eigen::Matrix<double, 6, 1>& e) {
  const Eigen::Matrix3d F = deformation(e);
  const Eigen::Matrix3d B = F * system.box.asDiagonal();
  Eigen::VectorXd x = system.positions;
  for (Eigen::Index p = 0; p < x.size() / 3; ++p) x.segment<3>(3 * p) = F * x.segment<3>(3 * p);
  const Eigen::Index n = x.size() - 3;  // particle 0 fixed: removes the translations
  Eigen::VectorXd g;
  for (int it = 0; it < 50; ++it) {
    internal::evaluate_energy(system, B, x, &g);
    if (g.tail(n).lpNorm<Eigen::Infinity>() < 1e-15) break;
    const Eigen::SparseMatrix<double> H = internal::energy_hessian(system, B, x);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H.bottomRightCorner(n, n));
    if (ldlt.info() != Eigen::Success) throw std::runtime_error("Newton: Hessian factorisation failed");
    x.tail(n) -= ldlt.solve(g.tail(n));
  }
  // ∂E/∂F at fixed reduced coordinates is Σ (∂E/∂arm) ⊗ (F⁻¹·arm) = virial·F⁻ᵀ.
  const Eigen::Matrix3d P = internal::evaluate_energy(system, B, x, nullptr).virial * F.inverse().transpose();
  Eigen::Matrix<double, 6, 1> s;
  s << P(0, 0), P(1, 1), P(2, 2), 0.5 * (P(1, 2) + P(2, 1)), 0.5 * (P(0, 2) + P(2, 0)),
      0.5 * (P(0, 1) + P(1, 0));
  return s;
}

// C by central differences with strain step h: error O(h²) from the third strain derivative.
inline Matrix6d finite_strain_stiffness(const Network& network, double h) {
  const internal::SpringSystem system = internal::make_spring_system(network);
  Matrix6d C;
  for (int J = 0; J < 6; ++J) {
    Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
    e(J) = h;
    const auto plus = relaxed_stress(system, e);
    e(J) = -h;
    const auto minus = relaxed_stress(system, e);
    C.col(J) = (plus - minus) / (2 * h * network.volume());
  }
  return C;
}

}  // namespace qrl::testing
