#pragma once
// The quadratic expansion of the energy about a stress-free reference under a homogeneous strain
// ε (Voigt, engineering shear) and non-affine displacements u:
//   E(u, ε) = ½·uᵀHu + uᵀΞε + ½·εᵀBε + O(3).
// At rest every spring contributes k·g⊗g with g the gradient of its length or angle with respect
// to (u, ε), which is how this assembles H, Ξ and B.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "mechanics/block_sparse.hpp"
#include "mechanics/spring_system.hpp"

namespace qrl::internal {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct StrainResponse {
  Eigen::Matrix<double, Eigen::Dynamic, 6> xi;  // Ξ = ∂²E/∂u∂ε, 3N×6
  Matrix6d born = Matrix6d::Zero();             // B = ∂²E/∂ε² = V·C_Born
};

// Ξ and B (cheap: one pass over the springs, no sparse structure).
StrainResponse assemble_strain_response(const SpringSystem& system);

// H = ∂²E/∂u² in 3×3 blocks, both triangles, without the rows and columns of `fixed_particle`
// (−1: none; fixing one particle removes the three translations, so block row b is particle b
// for b < fixed and b + 1 after it). Skips the angle loop entirely when there are no angles.
BlockSparse3 assemble_hessian_blocks(const SpringSystem& system, int fixed_particle);

// Upper triangle of H (3N×3N, compressed column-major), all particles (translations not removed).
Eigen::SparseMatrix<double> assemble_hessian_upper(const SpringSystem& system);

// Throws qrl::InvalidInput, naming the first spring not at rest in the reference configuration:
// the expansion above assumes a stress-free reference. A bond is at rest when
// |r − r0| ≤ tolerance·r0 (relative, so independent of the length unit), an angle spring when
// |θ − θ0| ≤ tolerance in radians (absolute; θ0 lies in (0, π), so the two scales are alike).
void require_stress_free(const SpringSystem& system, double tolerance = 1e-9);

}  // namespace qrl::internal
