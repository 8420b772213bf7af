#include "solvers/block_sparse.hpp"

#include <algorithm>
#include <stdexcept>

namespace qrl::internal {

namespace {

template <int M>
void multiply_fixed(int block_rows, const int* start, const int* column, const double* value,
                    const double* x, double* y) {
  // Threads only where a product is worth a parallel region (≈ 1 ms of work and up).
#pragma omp parallel for schedule(dynamic, 512) if (block_rows > 8192)
  for (int b = 0; b < block_rows; ++b) {
    double acc[3][M] = {};
    for (int p = start[b]; p < start[b + 1]; ++p) {
      const double* a = value + 9 * static_cast<long>(p);
      const double* xc = x + 3L * M * column[p];
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < M; ++k)
          acc[r][k] += a[3 * r] * xc[k] + a[3 * r + 1] * xc[M + k] + a[3 * r + 2] * xc[2 * M + k];
    }
    double* yr = y + 3L * M * b;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < M; ++k) yr[r * M + k] = acc[r][k];
  }
}

}  // namespace

BlockSparse3 BlockSparse3::from_upper(const Eigen::SparseMatrix<double>& upper) {
  if (upper.rows() % 3 != 0 || upper.rows() != upper.cols())
    throw std::invalid_argument("BlockSparse3: dimension must be a multiple of 3");
  BlockSparse3 m;
  const int nb = static_cast<int>(upper.rows() / 3);
  m.block_rows_ = nb;
  // Block pattern of the upper triangle: for each block column J, the block rows I ≤ J.
  std::vector<std::vector<int>> upper_rows(static_cast<size_t>(nb));
  std::vector<int> mark(static_cast<size_t>(nb), -1);
  for (int J = 0; J < nb; ++J) {
    for (int c = 3 * J; c < 3 * J + 3; ++c) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(upper, c); it; ++it) {
        const int I = static_cast<int>(it.row() / 3);
        if (mark[size_t(I)] != J) {
          mark[size_t(I)] = J;
          upper_rows[size_t(J)].push_back(I);
        }
      }
    }
    std::sort(upper_rows[size_t(J)].begin(), upper_rows[size_t(J)].end());
  }
  // Full pattern: block (I, J) and its mirror (J, I).
  std::vector<int> count(size_t(nb), 0);
  for (int J = 0; J < nb; ++J)
    for (int I : upper_rows[size_t(J)]) {
      ++count[size_t(I)];
      if (I != J) ++count[size_t(J)];
    }
  m.row_start_.assign(size_t(nb) + 1, 0);
  for (int b = 0; b < nb; ++b) m.row_start_[size_t(b) + 1] = m.row_start_[size_t(b)] + count[size_t(b)];
  m.column_.resize(size_t(m.row_start_.back()));
  std::vector<int> fill(m.row_start_.begin(), m.row_start_.end() - 1);
  // Rows receive their columns out of order (blocks and mirrors interleave): sorted below.
  for (int J = 0; J < nb; ++J)
    for (int I : upper_rows[size_t(J)]) {
      m.column_[size_t(fill[size_t(I)]++)] = J;
      if (I != J) m.column_[size_t(fill[size_t(J)]++)] = I;
    }
  m.diagonal_.assign(size_t(nb), -1);
  for (int b = 0; b < nb; ++b) {
    std::sort(m.column_.begin() + m.row_start_[size_t(b)], m.column_.begin() + m.row_start_[size_t(b) + 1]);
    for (int p = m.row_start_[size_t(b)]; p < m.row_start_[size_t(b) + 1]; ++p)
      if (m.column_[size_t(p)] == b) m.diagonal_[size_t(b)] = p;
  }
  m.value_.assign(9 * m.column_.size(), 0.0);
  auto position = [&m](int I, int J) {
    const auto first = m.column_.begin() + m.row_start_[size_t(I)];
    const auto last = m.column_.begin() + m.row_start_[size_t(I) + 1];
    return static_cast<long>(std::lower_bound(first, last, J) - m.column_.begin());
  };
  for (int c = 0; c < upper.cols(); ++c) {
    const int J = c / 3, cj = c % 3;
    for (Eigen::SparseMatrix<double>::InnerIterator it(upper, c); it; ++it) {
      const int r = static_cast<int>(it.row()), I = r / 3, ri = r % 3;
      m.value_[size_t(9 * position(I, J) + 3 * ri + cj)] = it.value();
      if (r != c) m.value_[size_t(9 * position(J, I) + 3 * cj + ri)] = it.value();
    }
  }
  return m;
}

void BlockSparse3::multiply(const MultiVector& X, MultiVector& Y) const {
  Y.resize(X.rows(), X.cols());
  const int* s = row_start_.data();
  const int* c = column_.data();
  const double* v = value_.data();
  switch (X.cols()) {
    case 1: multiply_fixed<1>(block_rows_, s, c, v, X.data(), Y.data()); break;
    case 2: multiply_fixed<2>(block_rows_, s, c, v, X.data(), Y.data()); break;
    case 3: multiply_fixed<3>(block_rows_, s, c, v, X.data(), Y.data()); break;
    case 4: multiply_fixed<4>(block_rows_, s, c, v, X.data(), Y.data()); break;
    case 5: multiply_fixed<5>(block_rows_, s, c, v, X.data(), Y.data()); break;
    case 6: multiply_fixed<6>(block_rows_, s, c, v, X.data(), Y.data()); break;
    default: throw std::invalid_argument("BlockSparse3::multiply: 1 to 6 right-hand sides");
  }
}

Eigen::Matrix3d BlockSparse3::diagonal_block(int b) const {
  Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
  const int p = diagonal_[size_t(b)];
  if (p >= 0)
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) d(r, k) = value_[size_t(9 * p + 3 * r + k)];
  return d;
}

}  // namespace qrl::internal
