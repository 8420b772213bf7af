#pragma once
// Block matrices for the unit tests of linalg/, built here from springs without mechanics/ (linalg
// depends on common alone, and so do its tests): `particles` on a ring, each joined to the next
// `reach` ones by a spring of random unit direction n and stiffness k ∈ [0.5, 2), and each held by
// a ground spring of stiffness `ground` (so H is positive definite for ground > 0, indefinite
// for ground < 0: the translations then have energy ground·particles):
//   H = Σ_springs k·(e_i − e_j)(e_i − e_j)ᵀ ⊗ n·nᵀ + ground·I.
// Every `stiff_every`-th particle i's spring to i + 1 is `contrast` times stiffer (0: none); those
// pairs are the strong groups a two-level preconditioner solves exactly. The dense form is built
// from the same springs independently of BlockSparse3.
#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "linalg/block_sparse.hpp"

namespace qrl::test {

struct SpringBlocksOptions {
  int particles = 40;
  int reach = 2;            // springs to the next `reach` particles on the ring (2·reach < particles)
  double ground = 0.05;     // stiffness of each particle's ground spring
  int stiff_every = 0;      // 0: no stiff springs
  double contrast = 1e6;
  unsigned long seed = 7;
  bool dense = true;        // also build the dense forms (not for thousands of particles)
};

struct SpringBlocks {
  internal::BlockSparse3 H;
  Eigen::MatrixXd dense;
  Eigen::MatrixXd absolute;  // the same sums of the terms' absolute values: the scale of rounding
  std::vector<std::vector<int>> strong_groups;
};

inline SpringBlocks spring_blocks(const SpringBlocksOptions& o) {
  const int n = o.particles;
  std::mt19937_64 random(o.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  struct Spring {
    int i, j;
    double k;
    Eigen::Vector3d n;
  };
  std::vector<Spring> springs;
  SpringBlocks out;
  for (int i = 0; i < n; ++i)
    for (int step = 1; step <= o.reach; ++step) {
      Eigen::Vector3d d(uniform(random) - 0.5, uniform(random) - 0.5, uniform(random) - 0.5);
      double k = 0.5 + 1.5 * uniform(random);
      if (o.stiff_every > 0 && step == 1 && i % o.stiff_every == 0 && i + 1 < n) {
        k *= o.contrast;
        out.strong_groups.push_back({i, i + 1});
      }
      springs.push_back({i, (i + step) % n, k, d.normalized()});
    }
  // The pattern: the diagonal a general block, the neighbours bond blocks (sorted, distinct).
  std::vector<int> row_start{0}, columns, bond_start{0}, bond_columns;
  for (int b = 0; b < n; ++b) {
    columns.push_back(b);
    row_start.push_back(static_cast<int>(columns.size()));
    std::vector<int> near;
    for (int step = 1; step <= o.reach; ++step) near.push_back((b + step) % n), near.push_back((b - step + n) % n);
    std::sort(near.begin(), near.end());
    bond_columns.insert(bond_columns.end(), near.begin(), near.end());
    bond_start.push_back(static_cast<int>(bond_columns.size()));
  }
  out.H = internal::BlockSparse3(row_start, columns, bond_start, bond_columns);
  if (o.dense) {
    out.dense = o.ground * Eigen::MatrixXd::Identity(3 * n, 3 * n);
    out.absolute = out.dense.cwiseAbs();
  }
  for (int b = 0; b < n; ++b) out.H.add(b, b, o.ground * Eigen::Matrix3d::Identity());
  for (const Spring& s : springs) {
    const Eigen::Matrix3d nn = s.k * s.n * s.n.transpose();
    out.H.add(s.i, s.i, nn);
    out.H.add(s.j, s.j, nn);
    out.H.set_bond_block(s.i, s.j, s.k, s.n);
    out.H.set_bond_block(s.j, s.i, s.k, s.n);
    if (!o.dense) continue;
    out.dense.block<3, 3>(3 * s.i, 3 * s.i) += nn;
    out.dense.block<3, 3>(3 * s.j, 3 * s.j) += nn;
    out.dense.block<3, 3>(3 * s.i, 3 * s.j) -= nn;
    out.dense.block<3, 3>(3 * s.j, 3 * s.i) -= nn;
    for (const auto& [I, J] : {std::pair{s.i, s.i}, {s.j, s.j}, {s.i, s.j}, {s.j, s.i}})
      out.absolute.block<3, 3>(3 * I, 3 * J) += nn.cwiseAbs();
  }
  return out;
}

// The upper triangle of a dense symmetric matrix as CHOLMOD takes it.
inline Eigen::SparseMatrix<double> upper_of(const Eigen::MatrixXd& dense) {
  Eigen::SparseMatrix<double> upper = dense.triangularView<Eigen::Upper>().toDenseMatrix().sparseView();
  upper.makeCompressed();
  return upper;
}

// The 2-norm condition number of a symmetric positive definite matrix.
inline double condition_number(const Eigen::MatrixXd& spd) {
  const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(spd).eigenvalues();
  return lambda.maxCoeff() / lambda.minCoeff();
}

// Columns of uniform random entries in [−1, 1), the same for a seed on every run.
inline internal::MultiVector random_columns(Eigen::Index rows, Eigen::Index columns, unsigned long seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  internal::MultiVector X(rows, columns);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < columns; ++j) X(i, j) = uniform(random);
  return X;
}

// Unit round-off.
constexpr double kUnitRoundOff = 1.1102230246251565e-16;

}  // namespace qrl::test
