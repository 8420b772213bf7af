#include "solvers/block_cg.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

using Eigen::Index;

// The vector operations below run on one thread: each costs O(n·m), a few percent of the product
// with H, and a parallel region per operation would cost more in synchronisation than it saves
// (badly so when the cores are shared). Serial sums are also independent of the thread count.
Eigen::VectorXd column_dots(const MultiVector& A, const MultiVector& B) {
  return A.cwiseProduct(B).colwise().sum().transpose();
}

}  // namespace

MultiVector block_cg(const BlockSparse3& H, const Preconditioner& M, const MultiVector& B,
                     const BlockCgOptions& options, BlockCgReport* report) {
  const Index n = H.rows(), m = B.cols();

  MultiVector X = MultiVector::Zero(n, m);
  MultiVector R = B, Z(n, m), P(n, m), Q(n, m);
  M.apply(R, Z);
  P = Z;
  Eigen::VectorXd rz = column_dots(R, Z);
  const Eigen::VectorXd b_norm = column_dots(B, B).cwiseSqrt();
  Eigen::VectorXd r_norm = b_norm;

  std::vector<int> iterations(static_cast<size_t>(m), 0);
  // A converged column gets alpha = 0 from then on: the shared products go on, its X and R stay.
  std::vector<char> active(static_cast<size_t>(m));
  auto threshold = [&](Index j) { return std::max(options.tolerance * b_norm(j), options.absolute_floor); };
  for (Index j = 0; j < m; ++j) active[size_t(j)] = r_norm(j) > threshold(j);

  std::vector<double> alphas, betas;  // column 0's Lanczos coefficients
  Eigen::RowVectorXd alpha(m), beta(m);

  for (int it = 0; it < options.max_iterations; ++it) {
    if (std::none_of(active.begin(), active.end(), [](char a) { return a != 0; })) break;
    H.multiply(P, Q);
    const Eigen::VectorXd pq = column_dots(P, Q);
    for (Index j = 0; j < m; ++j) {
      alpha(j) = 0.0;
      if (!active[size_t(j)]) continue;
      if (!(pq(j) > 0.0))
        throw UnstableLattice(
            "the Hessian is not positive definite (conjugate gradients met a direction of "
            "non-positive curvature): the lattice is mechanically unstable or floppy");
      alpha(j) = rz(j) / pq(j);
    }
    for (Index i = 0; i < n; ++i) {
      X.row(i) += alpha.cwiseProduct(P.row(i));
      R.row(i) -= alpha.cwiseProduct(Q.row(i));
    }
    M.apply(R, Z);
    const Eigen::VectorXd rz_new = column_dots(R, Z);
    r_norm = column_dots(R, R).cwiseSqrt();
    for (Index j = 0; j < m; ++j) {
      beta(j) = 0.0;
      if (!active[size_t(j)]) continue;
      ++iterations[size_t(j)];
      beta(j) = rz_new(j) / rz(j);
      if (j == 0) {
        alphas.push_back(alpha(j));
        betas.push_back(beta(j));
      }
      rz(j) = rz_new(j);
      if (r_norm(j) <= threshold(j)) active[size_t(j)] = 0;
    }
    for (Index i = 0; i < n; ++i) P.row(i) = Z.row(i) + beta.cwiseProduct(P.row(i));
  }

  if (report) {
    report->iterations = iterations;
    report->residuals.assign(size_t(m), 0.0);
    report->converged = std::none_of(active.begin(), active.end(), [](char a) { return a != 0; });
    for (Index j = 0; j < m; ++j) report->residuals[size_t(j)] = b_norm(j) > 0 ? r_norm(j) / b_norm(j) : 0.0;
    // Lanczos tridiagonal of M⁻¹H from the CG coefficients (Saad, Iterative Methods, §6.7.3),
    // solved as a tridiagonal problem: O(k²) even when CG ran for thousands of iterations.
    const Index k = static_cast<Index>(alphas.size());
    if (k > 0) {
      Eigen::VectorXd diagonal(k), off(std::max<Index>(k - 1, 1));
      for (Index i = 0; i < k; ++i) {
        diagonal(i) = 1.0 / alphas[size_t(i)] + (i > 0 ? betas[size_t(i - 1)] / alphas[size_t(i - 1)] : 0.0);
        if (i + 1 < k) off(i) = std::sqrt(betas[size_t(i)]) / alphas[size_t(i)];
      }
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver;
      solver.computeFromTridiagonal(diagonal, off.head(k - 1), Eigen::EigenvaluesOnly);
      const Eigen::VectorXd& ritz = solver.eigenvalues();
      report->ritz_min = ritz(0);
      report->ritz_max = ritz(k - 1);
    }
  }
  return X;
}

}  // namespace qrl::internal
