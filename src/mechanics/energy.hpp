#pragma once
// The full nonlinear energy of a spring system and its derivatives in any configuration: particle
// coordinates x (3N) in a box with matrix B (3×3, columns are the box vectors). Used by the
// dynamic and nonlinear paths and by the tests of the linear response.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "mechanics/spring_system.hpp"

namespace qrl::internal {

struct EnergyTerms {
  double energy = 0;
  // Σ over springs of (∂E/∂arm) ⊗ arm, i.e. V·σ (the virial stress times the volume); symmetric
  // for rotation-invariant springs.
  Eigen::Matrix3d virial = Eigen::Matrix3d::Zero();
};

// Energy; if gradient != nullptr, ∂E/∂x (resized to 3N) is written there.
EnergyTerms evaluate_energy(const SpringSystem& system, const Eigen::Matrix3d& box_matrix,
                            const Eigen::VectorXd& x, Eigen::VectorXd* gradient);

// Full Hessian ∂²E/∂x² (3N×3N, both triangles stored), including the terms proportional to the
// spring's deviation from rest. Built from triplets (36 per bond, 81 per angle spring, 16 bytes
// each): meant for checks and moderate systems; the static solver's H at rest comes from
// assemble_hessian_upper (linear_response.hpp).
Eigen::SparseMatrix<double> energy_hessian(const SpringSystem& system,
                                           const Eigen::Matrix3d& box_matrix,
                                           const Eigen::VectorXd& x);

}  // namespace qrl::internal
