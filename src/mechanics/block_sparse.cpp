#include "mechanics/block_sparse.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "qrl/error.hpp"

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

BlockSparse3::BlockSparse3(std::vector<int> row_start, std::vector<int> columns)
    : block_rows_(static_cast<int>(row_start.size()) - 1),
      row_start_(std::move(row_start)),
      column_(std::move(columns)),
      value_(9 * column_.size(), 0.0),
      diagonal_(size_t(block_rows_), -1) {
  for (int b = 0; b < block_rows_; ++b) diagonal_[size_t(b)] = position(b, b);
}

long BlockSparse3::position(int I, int J) const {
  const auto first = column_.begin() + row_start_[size_t(I)];
  const auto last = column_.begin() + row_start_[size_t(I) + 1];
  const auto it = std::lower_bound(first, last, J);
  return (it != last && *it == J) ? static_cast<long>(it - column_.begin()) : -1;
}

void BlockSparse3::add(int I, int J, const Eigen::Matrix3d& block) {
  const long p = position(I, J);
  if (p < 0) throw std::logic_error("BlockSparse3::add: block outside the pattern");
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(value_.data() + 9 * p) += block;
}

Eigen::SparseMatrix<double> BlockSparse3::upper() const {
  // H is symmetric, so the upper part of column 3J + c is the lower part of row 3J + c: the
  // blocks (J, I) with I ≤ J, entries (c, r) with 3I + r ≤ 3J + c.
  long nonzeros = 0;
  for (int J = 0; J < block_rows_; ++J)
    for (int p = row_start_[size_t(J)]; p < row_start_[size_t(J) + 1]; ++p)
      if (column_[size_t(p)] < J) nonzeros += 9;
  nonzeros += 6L * block_rows_;
  if (nonzeros > std::numeric_limits<int>::max())
    throw InvalidInput("the Hessian has " + std::to_string(nonzeros) +
                       " stored entries, more than 32-bit sparse indices allow; use a smaller network");
  const Eigen::Index n = rows();
  Eigen::SparseMatrix<double> m(n, n);
  m.resizeNonZeros(static_cast<Eigen::Index>(nonzeros));
  int* outer = m.outerIndexPtr();
  int* inner = m.innerIndexPtr();
  double* value = m.valuePtr();
  int pos = 0;
  outer[0] = 0;
  for (int J = 0; J < block_rows_; ++J) {
    for (int c = 0; c < 3; ++c) {
      for (int p = row_start_[size_t(J)]; p < row_start_[size_t(J) + 1]; ++p) {
        const int I = column_[size_t(p)];
        if (I > J) break;
        const double* block = value_.data() + 9 * static_cast<size_t>(p);
        for (int r = 0; r < 3 && 3 * I + r <= 3 * J + c; ++r) {
          inner[pos] = 3 * I + r;
          value[pos] = block[3 * c + r];
          ++pos;
        }
      }
      outer[3 * J + c + 1] = pos;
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
    case 7: multiply_fixed<7>(block_rows_, s, c, v, X.data(), Y.data()); break;  // six strains + a probe
    default: throw std::invalid_argument("BlockSparse3::multiply: 1 to 7 right-hand sides");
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
