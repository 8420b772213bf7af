#include "linalg/block_cg.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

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

// The state of one block CG run: the iterates, and per column the convergence bookkeeping.
class BlockCg {
 public:
  BlockCg(const BlockSparse3& H, const Preconditioner& M, MultiVector B, const BlockCgOptions& options,
          const MultiVector* initial)
      : H_(H), M_(M), o_(options), n_(H.rows()), m_(B.cols()) {
    b_norm_ = column_dots(B, B).cwiseSqrt();
    r_norm_ = b_norm_;
    X_ = MultiVector::Zero(n_, m_);
    // b_jᵀx_0, the start of the energy sums below (zero from x_0 = 0).
    energy_sum_.assign(size_t(m_), 0.0);
    // Q = H·P and Z = M⁻¹R share one block: Q is dead once R is updated, before Z is formed.
    R_ = std::move(B);
    P_.resize(n_, m_);
    QZ_.resize(n_, m_);
    if (initial != nullptr) {
      X_ = *initial;
      for (Index j = 0; j < m_; ++j) energy_sum_[size_t(j)] = R_.col(j).dot(X_.col(j));
      H_.multiply(X_, QZ_);
      R_ -= QZ_;
    }
    M_.apply(R_, QZ_);
    P_ = QZ_;
    rz_ = column_dots(R_, QZ_);
    iterations_.assign(size_t(m_), 0);
    // A converged column gets alpha = 0 from then on: the shared products go on, its X and R stay.
    active_.resize(size_t(m_));
    for (Index j = 0; j < m_; ++j) active_[size_t(j)] = r_norm_(j) > threshold(j);
    // Columns from `required` on ride along (a probe): they never keep CG going.
    required_ = options.required_columns >= 0 ? std::min<std::ptrdiff_t>(options.required_columns, m_) : m_;
    alpha_.resize(m_);
    beta_.resize(m_);
    tail_.assign(size_t(m_), std::numeric_limits<double>::infinity());
    last_terms_.resize(size_t(m_));
    best_tail_.assign(size_t(m_), std::numeric_limits<double>::infinity());
    best_at_.assign(size_t(m_), 0);
    residual_met_.assign(size_t(m_), 0);
    stagnated_.assign(size_t(m_), 0);
    // A right-hand side already below its threshold keeps x = 0: its whole error is round-off.
    for (Index j = 0; j < m_; ++j)
      if (!active_[size_t(j)]) residual_met_[size_t(j)] = 1, tail_[size_t(j)] = 0.0;
  }

  MultiVector run(BlockCgReport* report) {
    for (int it = 0; it < o_.max_iterations; ++it) {
      throw_if_interrupted(o_.interrupt, "conjugate gradients");
      if (!any_required_active()) break;
      step(it);
    }
    if (report) fill(*report);
    return std::move(X_);
  }

 private:
  double threshold(Index j) const { return std::max(o_.tolerance * b_norm_(j), o_.absolute_floor); }
  bool any_required_active() const {
    return std::any_of(active_.begin(), active_.begin() + required_, [](char a) { return a != 0; });
  }
  // Columns under energy control: those given an offset (others, e.g. a probe, meet the residual
  // tolerance alone).
  bool controlled(Index j) const { return o_.energy_tolerance > 0 && size_t(j) < o_.energy_offset.size(); }
  double energy_target() const {
    double scale = 0.0;
    for (Index j = 0; j < m_; ++j)
      if (controlled(j)) scale = std::max(scale, std::abs(o_.energy_offset[size_t(j)] - energy_sum_[size_t(j)]));
    return o_.energy_tolerance * scale;
  }
  // ‖x − x_{k+1}‖²_H = Σ_{i>k} t_i ≈ t_k·ρ/(1 − ρ), with ρ the largest of the last one-step ratios
  // t_i/t_{i−1} (the largest, not their mean, so that a slowing convergence is not extrapolated
  // as a fast one). Infinite while the terms do not decrease.
  static double tail_estimate(const std::vector<double>& t) {
    if (t.size() < 2) return std::numeric_limits<double>::infinity();
    double rho = 0.0;
    for (size_t i = 1; i < t.size(); ++i) rho = std::max(rho, t[i] / t[i - 1]);
    if (!(rho < 1.0)) return std::numeric_limits<double>::infinity();
    return t.back() * rho / (1.0 - rho);
  }

  // One iteration: the step lengths, the update of X and R, the preconditioned residual, each
  // column's bookkeeping and convergence, and the new directions.
  void step(int it) {
    H_.multiply(P_, QZ_);
    const Eigen::VectorXd pq = column_dots(P_, QZ_);
    for (Index j = 0; j < m_; ++j) {
      alpha_(j) = 0.0;
      if (!active_[size_t(j)]) continue;
      if (!(pq(j) > 0.0))
        throw UnstableLattice(
            "the Hessian is not positive definite (conjugate gradients met a direction of "
            "non-positive curvature): the lattice is mechanically unstable or floppy");
      alpha_(j) = rz_(j) / pq(j);
    }
    for_each_chunk(n_, [&](Index first, Index last) {
      for (Index i = first; i < last; ++i) {
        X_.row(i) += alpha_.cwiseProduct(P_.row(i));
        R_.row(i) -= alpha_.cwiseProduct(QZ_.row(i));
      }
    });
    M_.apply(R_, QZ_);
    const Eigen::VectorXd rz_new = column_dots(R_, QZ_);
    r_norm_ = column_dots(R_, R_).cwiseSqrt();
    for (Index j = 0; j < m_; ++j) account(j, rz_new(j));
    decide_convergence(it);
    for_each_chunk(n_, [&](Index first, Index last) {
      for (Index i = first; i < last; ++i) P_.row(i) = QZ_.row(i) + beta_.cwiseProduct(P_.row(i));
    });
  }

  // Column j's β, Lanczos coefficients, energy term and tail, and whether its residual is met.
  void account(Index j, double rz_new) {
    beta_(j) = 0.0;
    if (!active_[size_t(j)]) return;
    ++iterations_[size_t(j)];
    beta_(j) = rz_new / rz_(j);
    if (j == o_.lanczos_column) {
      alphas_.push_back(alpha_(j));
      betas_.push_back(beta_(j));
    }
    const double term = alpha_(j) * rz_(j);  // α_k·r_kᵀz_k, with the r_k, z_k before this step
    energy_sum_[size_t(j)] += term;
    auto& t = last_terms_[size_t(j)];
    t.push_back(term);
    if (t.size() > size_t(kRatioTerms) + 1) t.erase(t.begin());
    tail_[size_t(j)] = tail_estimate(t);
    rz_(j) = rz_new;
    residual_met_[size_t(j)] = r_norm_(j) <= threshold(j);
  }

  // A column with its residual met stops when its energy tail meets the target, or once the
  // tail stagnates above it.
  void decide_convergence(int it) {
    const double target = o_.energy_tolerance > 0 ? energy_target() : 0.0;
    for (Index j = 0; j < m_; ++j) {
      if (!active_[size_t(j)] || !residual_met_[size_t(j)]) continue;
      if (!controlled(j) || tail_[size_t(j)] <= target) {
        active_[size_t(j)] = 0;
        continue;
      }
      if (tail_[size_t(j)] < 0.5 * best_tail_[size_t(j)]) {
        best_tail_[size_t(j)] = tail_[size_t(j)];
        best_at_[size_t(j)] = it;
      } else if (it - best_at_[size_t(j)] > o_.stagnation_window) {
        active_[size_t(j)] = 0;
        stagnated_[size_t(j)] = 1;
      }
    }
  }

  void fill(BlockCgReport& report) const {
    report.iterations = iterations_;
    report.residuals.assign(size_t(m_), 0.0);
    report.converged = !any_required_active();
    report.stagnated = std::any_of(stagnated_.begin(), stagnated_.end(), [](char a) { return a != 0; });
    report.error_energy = tail_;
    report.solution_energy = energy_sum_;
    for (Index j = 0; j < m_; ++j) report.residuals[size_t(j)] = b_norm_(j) > 0 ? r_norm_(j) / b_norm_(j) : 0.0;
    // Lanczos tridiagonal of M⁻¹H from the CG coefficients (Saad, Iterative Methods, §6.7.3),
    // solved as a tridiagonal problem: O(k²) even when CG ran for thousands of iterations.
    const Index k = static_cast<Index>(alphas_.size());
    if (k == 0) return;
    Eigen::VectorXd diagonal(k), off(std::max<Index>(k - 1, 1));
    for (Index i = 0; i < k; ++i) {
      diagonal(i) = 1.0 / alphas_[size_t(i)] + (i > 0 ? betas_[size_t(i - 1)] / alphas_[size_t(i - 1)] : 0.0);
      if (i + 1 < k) off(i) = std::sqrt(betas_[size_t(i)]) / alphas_[size_t(i)];
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver;
    solver.computeFromTridiagonal(diagonal, off.head(k - 1), Eigen::EigenvaluesOnly);
    const Eigen::VectorXd& ritz = solver.eigenvalues();
    report.ritz_min = ritz(0);
    report.ritz_max = ritz(k - 1);
  }

  // Energy-norm error control (BlockCgOptions::energy_tolerance): per column the running sum of
  // the energy terms α_i·r_iᵀz_i (= b_jᵀx_k from x_0 = 0; from a start close to the solution,
  // b_jᵀx_0 is as good as a scale for the target), the last few terms, and the tail estimate.
  static constexpr int kRatioTerms = 5;
  const BlockSparse3& H_;
  const Preconditioner& M_;
  const BlockCgOptions& o_;
  const Index n_, m_;
  Eigen::VectorXd b_norm_, r_norm_, rz_;
  MultiVector X_, R_, P_, QZ_;
  std::vector<double> energy_sum_, tail_, best_tail_;
  std::vector<int> iterations_, best_at_;
  std::vector<char> active_, residual_met_, stagnated_;
  std::ptrdiff_t required_ = 0;
  std::vector<double> alphas_, betas_;  // the Lanczos coefficients of options.lanczos_column
  Eigen::RowVectorXd alpha_, beta_;
  std::vector<std::vector<double>> last_terms_;
};

}  // namespace

MultiVector block_cg(const BlockSparse3& H, const Preconditioner& M, MultiVector B,
                     const BlockCgOptions& options, BlockCgReport* report, const MultiVector* initial) {
  return BlockCg(H, M, std::move(B), options, initial).run(report);
}

}  // namespace qrl::internal
