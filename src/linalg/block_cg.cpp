#include "linalg/block_cg.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/interrupt.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

using Eigen::Index;

// The vector operations are split into fixed chunks of rows, the same on any thread count: the
// updates are elementwise, and a column's dot product is the sum of its chunks' partial sums taken
// in chunk order, so neither depends on how chunks are shared among threads. Threads are used
// where the vectors are large enough to be worth a parallel region (as for the products with H).
constexpr Index kChunkRows = 4096;

Index chunks_of(Index rows) { return (rows + kChunkRows - 1) / kChunkRows; }

// Calls f(first, last) for each chunk of rows.
template <class F>
void for_each_chunk(Index rows, F f) {
  const Index chunks = chunks_of(rows);
#pragma omp parallel for schedule(static) if (chunks > 6)
  for (Index c = 0; c < chunks; ++c) f(c * kChunkRows, std::min(rows, (c + 1) * kChunkRows));
}

// Σ_i A(i, j)·B(i, j) per column j, over rows [first, last), added to sum[0 … m): rows in order,
// each column its own sum (the compiler vectorises across the columns, which reorders nothing).
template <int M>
void add_column_dots(const double* a, const double* b, Index first, Index last, Index m, double* sum) {
  const Index width = M > 0 ? M : m;
  double acc[8] = {};
  for (Index i = first; i < last; ++i)
    for (Index j = 0; j < width; ++j) acc[j] += a[i * width + j] * b[i * width + j];
  for (Index j = 0; j < width; ++j) sum[j] = acc[j];
}

Eigen::VectorXd column_dots(const MultiVector& A, const MultiVector& B) {
  const Index m = A.cols();
  if (m > 8) return A.cwiseProduct(B).colwise().sum().transpose();  // not used by qrl (≤ 8 columns)
  Eigen::MatrixXd partial(m, chunks_of(A.rows()));
  for_each_chunk(A.rows(), [&](Index first, Index last) {
    double* sum = partial.col(first / kChunkRows).data();
    if (m == 8)
      add_column_dots<8>(A.data(), B.data(), first, last, m, sum);
    else
      add_column_dots<0>(A.data(), B.data(), first, last, m, sum);
  });
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(m);
  for (Index c = 0; c < partial.cols(); ++c) sum += partial.col(c);
  return sum;
}

}  // namespace

MultiVector block_cg(const BlockSparse3& H, const Preconditioner& M, MultiVector B,
                     const BlockCgOptions& options, BlockCgReport* report, const MultiVector* initial) {
  const Index n = H.rows(), m = B.cols();
  const Eigen::VectorXd b_norm = column_dots(B, B).cwiseSqrt();
  Eigen::VectorXd r_norm = b_norm;

  MultiVector X = MultiVector::Zero(n, m);
  // b_jᵀx_0, the start of the energy sums below (zero from x_0 = 0).
  std::vector<double> energy_sum(size_t(m), 0.0);
  // Q = H·P and Z = M⁻¹R share one block: Q is dead once R is updated, before Z is formed.
  MultiVector R = std::move(B), P(n, m), QZ(n, m);
  if (initial != nullptr) {
    X = *initial;
    for (Index j = 0; j < m; ++j) energy_sum[size_t(j)] = R.col(j).dot(X.col(j));
    H.multiply(X, QZ);
    R -= QZ;
  }
  M.apply(R, QZ);
  P = QZ;
  Eigen::VectorXd rz = column_dots(R, QZ);

  std::vector<int> iterations(static_cast<size_t>(m), 0);
  // A converged column gets alpha = 0 from then on: the shared products go on, its X and R stay.
  std::vector<char> active(static_cast<size_t>(m));
  auto threshold = [&](Index j) { return std::max(options.tolerance * b_norm(j), options.absolute_floor); };
  for (Index j = 0; j < m; ++j) active[size_t(j)] = r_norm(j) > threshold(j);

  // Columns from `required` on ride along (a probe): they never keep CG going.
  const std::ptrdiff_t required =
      options.required_columns >= 0 ? std::min<std::ptrdiff_t>(options.required_columns, m) : m;
  std::vector<double> alphas, betas;  // the Lanczos coefficients of options.lanczos_column
  Eigen::RowVectorXd alpha(m), beta(m);

  // Energy-norm error control (BlockCgOptions::energy_tolerance): per column the running sum of
  // the energy terms α_i·r_iᵀz_i (= b_jᵀx_k), the last few terms, and the tail estimate.
  const bool control_energy = options.energy_tolerance > 0;
  constexpr int kRatioTerms = 5;
  // b_jᵀx_k: from the start, plus α_i·r_iᵀz_i per step (exactly so from x_0 = 0; from a start
  // close to the solution, b_jᵀx_0 is as good as a scale for the target).
  std::vector<double> tail(size_t(m), std::numeric_limits<double>::infinity());
  std::vector<std::vector<double>> last_terms(static_cast<size_t>(m));
  std::vector<double> best_tail(size_t(m), std::numeric_limits<double>::infinity());
  std::vector<int> best_at(size_t(m), 0);
  std::vector<char> residual_met(size_t(m), 0), stagnated(size_t(m), 0);
  // A right-hand side already below its threshold keeps x = 0: its whole error is round-off.
  for (Index j = 0; j < m; ++j)
    if (!active[size_t(j)]) residual_met[size_t(j)] = 1, tail[size_t(j)] = 0.0;
  // Columns under energy control: those given an offset (others, e.g. a probe, meet the residual
  // tolerance alone).
  auto controlled = [&](Index j) { return control_energy && size_t(j) < options.energy_offset.size(); };
  auto energy_target = [&]() {
    double scale = 0.0;
    for (Index j = 0; j < m; ++j)
      if (controlled(j)) scale = std::max(scale, std::abs(options.energy_offset[size_t(j)] - energy_sum[size_t(j)]));
    return options.energy_tolerance * scale;
  };
  // ‖x − x_{k+1}‖²_H = Σ_{i>k} t_i ≈ t_k·ρ/(1 − ρ), with ρ the largest of the last one-step ratios
  // t_i/t_{i−1} (the largest, not their mean, so that a slowing convergence is not extrapolated
  // as a fast one). Infinite while the terms do not decrease.
  auto tail_estimate = [&](const std::vector<double>& t) {
    if (t.size() < 2) return std::numeric_limits<double>::infinity();
    double rho = 0.0;
    for (size_t i = 1; i < t.size(); ++i) rho = std::max(rho, t[i] / t[i - 1]);
    if (!(rho < 1.0)) return std::numeric_limits<double>::infinity();
    return t.back() * rho / (1.0 - rho);
  };

  for (int it = 0; it < options.max_iterations; ++it) {
    throw_if_interrupted(options.interrupt, "conjugate gradients");
    if (std::none_of(active.begin(), active.begin() + required, [](char a) { return a != 0; })) break;
    H.multiply(P, QZ);
    const Eigen::VectorXd pq = column_dots(P, QZ);
    for (Index j = 0; j < m; ++j) {
      alpha(j) = 0.0;
      if (!active[size_t(j)]) continue;
      if (!(pq(j) > 0.0))
        throw UnstableLattice(
            "the Hessian is not positive definite (conjugate gradients met a direction of "
            "non-positive curvature): the lattice is mechanically unstable or floppy");
      alpha(j) = rz(j) / pq(j);
    }
    for_each_chunk(n, [&](Index first, Index last) {
      for (Index i = first; i < last; ++i) {
        X.row(i) += alpha.cwiseProduct(P.row(i));
        R.row(i) -= alpha.cwiseProduct(QZ.row(i));
      }
    });
    M.apply(R, QZ);
    const Eigen::VectorXd rz_new = column_dots(R, QZ);
    r_norm = column_dots(R, R).cwiseSqrt();
    for (Index j = 0; j < m; ++j) {
      beta(j) = 0.0;
      if (!active[size_t(j)]) continue;
      ++iterations[size_t(j)];
      beta(j) = rz_new(j) / rz(j);
      if (j == options.lanczos_column) {
        alphas.push_back(alpha(j));
        betas.push_back(beta(j));
      }
      const double term = alpha(j) * rz(j);  // α_k·r_kᵀz_k, with the r_k, z_k before this step
      energy_sum[size_t(j)] += term;
      auto& t = last_terms[size_t(j)];
      t.push_back(term);
      if (t.size() > size_t(kRatioTerms) + 1) t.erase(t.begin());
      tail[size_t(j)] = tail_estimate(t);
      rz(j) = rz_new(j);
      residual_met[size_t(j)] = r_norm(j) <= threshold(j);
    }
    const double target = control_energy ? energy_target() : 0.0;
    for (Index j = 0; j < m; ++j) {
      if (!active[size_t(j)] || !residual_met[size_t(j)]) continue;
      if (!controlled(j) || tail[size_t(j)] <= target) {
        active[size_t(j)] = 0;
        continue;
      }
      // Still above the energy target with the residual met: stop once it stagnates.
      if (tail[size_t(j)] < 0.5 * best_tail[size_t(j)]) {
        best_tail[size_t(j)] = tail[size_t(j)];
        best_at[size_t(j)] = it;
      } else if (it - best_at[size_t(j)] > options.stagnation_window) {
        active[size_t(j)] = 0;
        stagnated[size_t(j)] = 1;
      }
    }
    for_each_chunk(n, [&](Index first, Index last) {
      for (Index i = first; i < last; ++i) P.row(i) = QZ.row(i) + beta.cwiseProduct(P.row(i));
    });
  }

  if (report) {
    report->iterations = iterations;
    report->residuals.assign(size_t(m), 0.0);
    report->converged = std::none_of(active.begin(), active.begin() + required, [](char a) { return a != 0; });
    report->stagnated = std::any_of(stagnated.begin(), stagnated.end(), [](char a) { return a != 0; });
    report->error_energy = tail;
    report->solution_energy = energy_sum;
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
