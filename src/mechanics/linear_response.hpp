#pragma once
// The quadratic expansion of the energy about a stress-free reference under a homogeneous strain
// ε (Voigt, engineering shear) and non-affine displacements u:
//   E(u, ε) = ½·uᵀHu + uᵀΞε + ½·εᵀBε + O(3).
// At rest every spring contributes k·g⊗g with g the gradient of its length or angle with respect
// to (u, ε), which is how this assembles H, Ξ and B.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "linalg/block_sparse.hpp"
#include "mechanics/spring_system.hpp"

namespace qrl::internal {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct StrainResponse {
  Eigen::Matrix<double, Eigen::Dynamic, 6> xi;  // Ξ = ∂²E/∂u∂ε, 3N×6
  Matrix6d born = Matrix6d::Zero();             // B = ∂²E/∂ε² = V·C_Born
};

// One spring's first-order terms at the reference: its stiffness k (a bond's energy/length², an
// angle spring's energy/rad²), the `count` particles it moves (2 for a bond: i, j; 3 for an angle
// spring: vertex, arm1, arm2), ∂q/∂x_p of each and ∂q/∂ε (Voigt, engineering shear), q its length
// or angle. It adds k·g⊗g to the Hessian of (u, ε).
struct SpringGradient {
  double stiffness = 0;
  int count = 0;
  int particle[3] = {0, 0, 0};
  Eigen::Vector3d gradient[3];
  Eigen::Matrix<double, 6, 1> strain;
};
// Every spring's, bonds first, then angle springs, in the system's order (the same terms as H, Ξ
// and B are assembled from).
std::vector<SpringGradient> spring_gradients(const SpringSystem& system);

// Ξ and B (cheap: one pass over the springs, no sparse structure).
StrainResponse assemble_strain_response(const SpringSystem& system);

// H = ∂²E/∂u² in 3×3 blocks, both triangles, without the rows and columns of `fixed_particle`
// (−1: none; fixing one particle removes the three translations, so block row b is particle b
// for b < fixed and b + 1 after it). Skips the angle loop entirely when there are no angles.
BlockSparse3 assemble_hessian_blocks(const SpringSystem& system, int fixed_particle);

// Upper triangle of H (3N×3N, compressed column-major), all particles (translations not removed).
Eigen::SparseMatrix<double> assemble_hessian_upper(const SpringSystem& system);

// The stiffness of the relaxed lattice as a sum over springs (the energy form). For strain
// directions S (6×m, column c a Voigt strain s_c) and U = H⁻¹·Ξ·S (3(N−1)×m, the rows of
// `fixed_particle` removed as in assemble_hessian_blocks), the elongation (or angle change) of
// spring s under the relaxed strain s_c is δ_s(c) = g_ε,s·s_c − g_u,s·U_c, and
//   solved(c, c') = Σ_s k_s·δ_s(c)·δ_s(c')  = s_cᵀ(B − 2ΞᵀU + UᵀHU)s_c' -> V·s_cᵀC s_c',
//   mixed(i, c)   = Σ_s k_s·g_ε,s(i)·δ_s(c)  = (B·S − ΞᵀU)(i, c)        -> V·(C·S)(i, c).
// `solved` is variational: U's error e adds exactly e_cᵀH·e_c' to it (an error quadratic in e,
// and ≥ 0 on the diagonal); `mixed` is linear in e. Summing spring energies avoids the
// cancellation of B − ΞᵀH⁻¹Ξ, which loses the digits of B/C (stiffness contrast makes that ratio
// as large as the contrast): each term k·δ² is computed to a few ulps of itself.
struct RelaxedStiffness {
  Eigen::MatrixXd solved;                          // m×m, symmetric
  Eigen::Matrix<double, 6, Eigen::Dynamic> mixed;  // 6×m
  // Per column c: an estimate of the round-off in solved(c, c) (4ε·Σ|k|·|δ|·(sum of the magnitudes
  // δ was computed from) + ε·√M·Σ|k|·δ² for the summation of M springs; the √M is the usual
  // statistical model of accumulated rounding, not the worst case M).
  Eigen::VectorXd rounding;
};
RelaxedStiffness relaxed_stiffness(const SpringSystem& system, const Eigen::Matrix<double, 6, Eigen::Dynamic>& S,
                                   const MultiVector& U, int fixed_particle);

// Each spring's Hessian weight |k|·Σ_p‖∂q/∂x_p‖² (the trace of its k·g⊗g over the particles it
// moves), bonds first, then angle springs, in the system's order.
std::vector<double> spring_hessian_weights(const SpringSystem& system);

// Σ of those weights: the trace of H with |k|, the scale Ξ is measured against (each spring's
// k·g_u⊗g_ε is bounded by this and the Born term's trace, by Cauchy–Schwarz).
double hessian_trace(const SpringSystem& system);

// Groups of particles joined by strong springs: those whose Hessian weight |k|·Σ_p‖∂q/∂x_p‖²
// (the trace of the spring's k·g⊗g) exceeds `contrast` times the median weight. Union–find over
// the strong springs' particles; only groups of two or more particles are returned, each sorted
// ascending, the groups ordered by their first particle. Empty when no spring is strong — the
// case of every network without stiffness contrast.
std::vector<std::vector<int>> strongly_coupled_particles(const SpringSystem& system, double contrast);

// Throws qrl::InvalidInput, naming the first spring not at rest in the reference configuration:
// the expansion above assumes a stress-free reference. A bond is at rest when
// |r − r0| ≤ tolerance·r0 (relative, so independent of the length unit), an angle spring when
// |θ − θ0| ≤ tolerance in radians (absolute; θ0 lies in (0, π), so the two scales are alike).
void require_stress_free(const SpringSystem& system, double tolerance = 1e-9);

}  // namespace qrl::internal
