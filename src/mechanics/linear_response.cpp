#include "mechanics/linear_response.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "mechanics/spring_terms.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// ∂q/∂e from the arm derivatives of a spring coordinate q: with D = Σ_arms (∂q/∂arm) ⊗ arm, the
// affine strain arm → (I + ε)·arm changes q by Σ_αβ D_αβ·ε_αβ. A shear e_4 = 2ε_23 sets
// ε_23 = ε_32 = e_4/2, so its entry is ½(D_23 + D_32); likewise e_5, e_6. (For a bond,
// D = r·n nᵀ.)
Vector6d strain_gradient(const Eigen::Matrix3d& d) {
  Vector6d g;
  g << d(0, 0), d(1, 1), d(2, 2), 0.5 * (d(1, 2) + d(2, 1)), 0.5 * (d(0, 2) + d(2, 0)),
      0.5 * (d(0, 1) + d(1, 0));
  return g;
}

// The gradients of an angle with respect to its particles (vertex, arm1, arm2): the vertex
// starts both arms, so it gets minus their sum.
struct AngleParticleGradients {
  int particle[3];
  Eigen::Vector3d g[3];
  Vector6d arms;  // ∂θ/∂(a, b), kept for the strain gradient
};

AngleParticleGradients angle_particle_gradients(const PeriodicAngle& spring,
                                                const Eigen::Vector3d& a,
                                                const Eigen::Vector3d& b) {
  AngleParticleGradients out{{spring.vertex, spring.arm1, spring.arm2}, {}, angle_gradient(a, b)};
  out.g[1] = out.arms.head<3>();
  out.g[2] = out.arms.tail<3>();
  out.g[0] = -(out.g[1] + out.g[2]);
  return out;
}

// The upper triangle of H in 3×3 blocks: block column c lists the particles r ≤ c that share a
// spring with c, sorted, so c itself (the diagonal block) comes last. A bond couples its two
// particles, an angle all three of its particles.
class UpperBlockPattern {
 public:
  explicit UpperBlockPattern(const SpringSystem& system) {
    const int n = system.particles;
    // Counting sort of the coupled pairs by their larger particle, then deduplicate each column
    // (most angle pairs repeat a bond) and sort what is left: linear in the number of springs,
    // no per-pair allocation.
    start_.assign(static_cast<std::size_t>(n) + 1, 0);
    for_each_pair(system, [this](int, int col) { ++start_[col + 1]; });
    for (int c = 0; c < n; ++c) ++start_[c + 1];  // the diagonal block
    for (int c = 0; c < n; ++c) start_[c + 1] += start_[c];
    rows_.resize(start_[n]);
    std::vector<std::size_t> next(start_.begin(), start_.end() - 1);
    for_each_pair(system, [this, &next](int row, int col) { rows_[next[col]++] = row; });
    for (int c = 0; c < n; ++c) rows_[next[c]++] = c;

    std::vector<int> seen_in(static_cast<std::size_t>(n), -1);  // last column a row was kept in
    std::size_t kept = 0;
    for (int c = 0; c < n; ++c) {
      const std::size_t first = kept;
      for (std::size_t k = start_[c]; k < start_[c + 1]; ++k) {
        const int r = rows_[k];
        if (seen_in[r] == c) continue;
        seen_in[r] = c;
        rows_[kept++] = r;  // kept ≤ k: compacting in place never overtakes the reading
      }
      start_[c] = first;
      std::sort(rows_.begin() + static_cast<std::ptrdiff_t>(first),
                rows_.begin() + static_cast<std::ptrdiff_t>(kept));
    }
    start_[n] = kept;
    rows_.resize(kept);
  }

  int blocks_in_column(int col) const { return static_cast<int>(start_[col + 1] - start_[col]); }
  int row(int col, int t) const { return rows_[start_[col] + static_cast<std::size_t>(t)]; }

  // Index t of block row `row` within block column `col` (row ≤ col, and the two coupled).
  int slot(int row, int col) const {
    if (row == col) return blocks_in_column(col) - 1;
    const auto begin = rows_.begin() + static_cast<std::ptrdiff_t>(start_[col]);
    return static_cast<int>(std::lower_bound(begin, begin + blocks_in_column(col), row) - begin);
  }

 private:
  // Calls f(smaller, larger) for every pair of distinct particles a spring couples.
  template <class F>
  static void for_each_pair(const SpringSystem& system, F f) {
    const auto pair = [&f](int p, int q) { p < q ? f(p, q) : f(q, p); };
    for (const PeriodicBond& bond : system.bonds) pair(bond.i, bond.j);
    for (const PeriodicAngle& spring : system.angles) {
      pair(spring.vertex, spring.arm1);
      pair(spring.vertex, spring.arm2);
      pair(spring.arm1, spring.arm2);
    }
  }

  std::vector<std::size_t> start_;  // block column c's rows are rows_[start_[c], start_[c + 1])
  std::vector<int> rows_;
};

// Lays out, then fills, the upper triangle of H in a matrix shaped by an UpperBlockPattern:
// column 3c + β holds, for each block row r_t of block column c, the rows 3r_t .. 3r_t + 2, except
// the diagonal block (last), which stops at row 3c + β. So entry (3r_t + α, 3c + β) sits at
// outer[3c + β] + 3t + α, and values go straight into the compressed arrays.
class UpperHessian {
 public:
  // Formats `matrix` (3N×3N, all values zero) and keeps a reference to it for add(). Works in
  // place: Eigen 3.4's SparseMatrix has no move constructor, so a member would be copied out.
  UpperHessian(const UpperBlockPattern& pattern, Eigen::SparseMatrix<double>& matrix)
      : pattern_(pattern), matrix_(matrix) {
    const int particles = static_cast<int>(matrix.cols() / 3);
    std::int64_t nonzeros = 0;
    for (int c = 0; c < particles; ++c) nonzeros += 9 * (pattern.blocks_in_column(c) - 1) + 6;
    if (nonzeros > std::numeric_limits<int>::max())
      throw InvalidInput("the Hessian has " + std::to_string(nonzeros) +
                         " nonzeros, more than 32-bit sparse indices allow; use a smaller network");
    matrix_.resizeNonZeros(static_cast<Eigen::Index>(nonzeros));
    int* outer = matrix_.outerIndexPtr();
    int* inner = matrix_.innerIndexPtr();
    int pos = 0;
    outer[0] = 0;
    for (int c = 0; c < particles; ++c) {
      const int blocks = pattern.blocks_in_column(c);
      for (int beta = 0; beta < 3; ++beta) {
        for (int t = 0; t + 1 < blocks; ++t)
          for (int alpha = 0; alpha < 3; ++alpha) inner[pos++] = 3 * pattern.row(c, t) + alpha;
        for (int alpha = 0; alpha <= beta; ++alpha) inner[pos++] = 3 * c + alpha;
        outer[3 * c + beta + 1] = pos;
      }
    }
    std::fill(matrix_.valuePtr(), matrix_.valuePtr() + nonzeros, 0.0);
  }

  // Adds k·g_p⊗g_q to block (p, q) and, by symmetry, its transpose to (q, p); only the one in the
  // upper triangle is stored. For p == q only the diagonal block's upper half is written.
  void add(int p, int q, const Eigen::Vector3d& gp, const Eigen::Vector3d& gq, double k) {
    if (p > q) return add(q, p, gq, gp, k);
    const int t = pattern_.slot(p, q);
    const int* outer = matrix_.outerIndexPtr();
    double* values = matrix_.valuePtr();
    for (int beta = 0; beta < 3; ++beta) {
      double* column = values + outer[3 * q + beta] + 3 * t;
      const double kg = k * gq[beta];
      const int rows = p == q ? beta + 1 : 3;
      for (int alpha = 0; alpha < rows; ++alpha) column[alpha] += kg * gp[alpha];
    }
  }

 private:
  const UpperBlockPattern& pattern_;
  Eigen::SparseMatrix<double>& matrix_;
};

std::string describe(double value) {
  std::ostringstream out;
  out.precision(15);
  out << value;
  return out.str();
}

}  // namespace

StrainResponse assemble_strain_response(const SpringSystem& system) {
  StrainResponse response;
  response.xi.setZero(3 * system.particles, 6);
  // B accumulates in its lower triangle and is mirrored at the end, so it is exactly symmetric
  // ((k·s)·sᵀ would round its two triangles differently).
  auto born = response.born.selfadjointView<Eigen::Lower>();  // a view: updates response.born
  const Eigen::Matrix3d box = system.box.asDiagonal();
  for (const PeriodicBond& bond : system.bonds) {
    const Eigen::Vector3d a = arm(system.positions, box, bond.i, bond.j, bond.shift);
    const Eigen::Vector3d n = length_gradient(a);
    const Vector6d strain = strain_gradient(n * a.transpose());
    const Eigen::Matrix<double, 3, 6> block = bond.stiffness * n * strain.transpose();
    response.xi.middleRows<3>(3 * bond.j) += block;
    response.xi.middleRows<3>(3 * bond.i) -= block;
    born.rankUpdate(strain, bond.stiffness);
  }
  for (const PeriodicAngle& spring : system.angles) {
    const Eigen::Vector3d a = arm(system.positions, box, spring.vertex, spring.arm1, spring.shift1);
    const Eigen::Vector3d b = arm(system.positions, box, spring.vertex, spring.arm2, spring.shift2);
    const AngleParticleGradients g = angle_particle_gradients(spring, a, b);
    const Vector6d strain =
        strain_gradient(g.arms.head<3>() * a.transpose() + g.arms.tail<3>() * b.transpose());
    for (int p = 0; p < 3; ++p)
      response.xi.middleRows<3>(3 * g.particle[p]) +=
          spring.stiffness * g.g[p] * strain.transpose();
    born.rankUpdate(strain, spring.stiffness);
  }
  response.born.triangularView<Eigen::StrictlyUpper>() = response.born.transpose();
  return response;
}

Eigen::SparseMatrix<double> assemble_hessian_upper(const SpringSystem& system) {
  const UpperBlockPattern pattern(system);
  Eigen::SparseMatrix<double> matrix(3 * system.particles, 3 * system.particles);
  UpperHessian hessian(pattern, matrix);
  const Eigen::Matrix3d box = system.box.asDiagonal();
  for (const PeriodicBond& bond : system.bonds) {
    // ∂r/∂x_i = −n, ∂r/∂x_j = n: blocks k·n nᵀ on the diagonal, −k·n nᵀ off it.
    const Eigen::Vector3d n =
        length_gradient(arm(system.positions, box, bond.i, bond.j, bond.shift));
    hessian.add(bond.i, bond.i, n, n, bond.stiffness);
    hessian.add(bond.j, bond.j, n, n, bond.stiffness);
    hessian.add(bond.i, bond.j, n, n, -bond.stiffness);
  }
  for (const PeriodicAngle& spring : system.angles) {
    const Eigen::Vector3d a = arm(system.positions, box, spring.vertex, spring.arm1, spring.shift1);
    const Eigen::Vector3d b = arm(system.positions, box, spring.vertex, spring.arm2, spring.shift2);
    const AngleParticleGradients g = angle_particle_gradients(spring, a, b);
    for (int p = 0; p < 3; ++p)
      for (int q = p; q < 3; ++q)
        hessian.add(g.particle[p], g.particle[q], g.g[p], g.g[q], spring.stiffness);
  }
  return matrix;
}

void require_stress_free(const SpringSystem& system, double tolerance) {
  const Eigen::Matrix3d box = system.box.asDiagonal();
  const std::string why = "; qrl computes the stiffness of a stress-free reference";
  for (std::size_t s = 0; s < system.bonds.size(); ++s) {
    const PeriodicBond& bond = system.bonds[s];
    const double r = length(arm(system.positions, box, bond.i, bond.j, bond.shift));
    // Written so that a NaN length fails too.
    if (!(std::abs(r - bond.rest_length) <= tolerance * bond.rest_length))
      throw InvalidInput("bond " + std::to_string(s) + " (" + std::to_string(bond.i) + "-" +
                         std::to_string(bond.j) + ") is not at rest: length " + describe(r) +
                         " vs rest length " + describe(bond.rest_length) + " (relative tolerance " +
                         describe(tolerance) + ")" + why);
  }
  for (std::size_t s = 0; s < system.angles.size(); ++s) {
    const PeriodicAngle& spring = system.angles[s];
    const double theta =
        angle(arm(system.positions, box, spring.vertex, spring.arm1, spring.shift1),
              arm(system.positions, box, spring.vertex, spring.arm2, spring.shift2));
    if (!(std::abs(theta - spring.rest_angle) <= tolerance))
      throw InvalidInput("angle spring " + std::to_string(s) + " (vertex " +
                         std::to_string(spring.vertex) + ", arms " + std::to_string(spring.arm1) +
                         " and " + std::to_string(spring.arm2) + ") is not at rest: angle " +
                         describe(theta) + " rad vs rest angle " + describe(spring.rest_angle) +
                         " rad (absolute tolerance " + describe(tolerance) + " rad)" + why);
  }
}

}  // namespace qrl::internal
