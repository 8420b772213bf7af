#include "linalg/block_sparse.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// One block row of Y = A·X for M right-hand sides: the row's blocks in storage order, each
// column's sum in the same order whatever the instruction set (the M columns are independent, so
// vectorising across them reorders nothing).
struct Pattern {
  const int* start;
  const int* column;
  const double* value;
  const int* bond_start;
  const int* bond_column;
  const double* bond_value;
};

template <int M>
inline __attribute__((always_inline)) void multiply_row(int b, const Pattern& A, const double* x, double* y) {
  double acc[3][M] = {};
  for (int p = A.start[b]; p < A.start[b + 1]; ++p) {
    const double* a = A.value + 9 * static_cast<long>(p);
    const double* xc = x + 3L * M * A.column[p];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < M; ++k)
        acc[r][k] += a[3 * r] * xc[k] + a[3 * r + 1] * xc[M + k] + a[3 * r + 2] * xc[2 * M + k];
  }
  // Bond blocks: −w (w·x), 3 values and 6 products per column instead of 9 and 9.
  for (int q = A.bond_start[b]; q < A.bond_start[b + 1]; ++q) {
    const double* w = A.bond_value + 3 * static_cast<long>(q);
    const double* xc = x + 3L * M * A.bond_column[q];
    for (int k = 0; k < M; ++k) {
      const double t = w[0] * xc[k] + w[1] * xc[M + k] + w[2] * xc[2 * M + k];
      for (int r = 0; r < 3; ++r) acc[r][k] -= w[r] * t;
    }
  }
  double* yr = y + 3L * M * b;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < M; ++k) yr[r * M + k] = acc[r][k];
}

// Threads only where a product is worth a parallel region (≈ 1 ms of work and up).
template <int M>
void multiply_baseline(int block_rows, const Pattern& A, const double* x, double* y) {
#pragma omp parallel for schedule(dynamic, 512) if (block_rows > 8192)
  for (int b = 0; b < block_rows; ++b) multiply_row<M>(b, A, x, y);
}

// The same loop compiled for AVX2, chosen at run time where the processor has it: 4 columns per
// instruction instead of 2 (measured N = 20, 8 columns: 7.1 ms per product instead of 12.3). AVX2
// without FMA, so that every product and sum rounds as in the baseline: the same bits on any
// x86-64 (a fused multiply-add would round once where the baseline rounds twice).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define QRL_HAVE_AVX2_KERNEL 1
template <int M>
__attribute__((target("avx2"))) void multiply_avx2(int block_rows, const Pattern& A, const double* x,
                                                   double* y) {
#pragma omp parallel for schedule(dynamic, 512) if (block_rows > 8192)
  for (int b = 0; b < block_rows; ++b) multiply_row<M>(b, A, x, y);
}

bool processor_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#endif

template <int M>
void multiply_fixed(int block_rows, const Pattern& A, const double* x, double* y, bool fastest) {
#ifdef QRL_HAVE_AVX2_KERNEL
  if (fastest && processor_has_avx2()) return multiply_avx2<M>(block_rows, A, x, y);
#endif
  (void)fastest;
  multiply_baseline<M>(block_rows, A, x, y);
}

// Whether start/columns are CSR rows of `rows` block rows: start from 0, non-decreasing, ending at
// columns.size(), and each row's columns strictly ascending within [0, rows).
bool well_formed(const std::vector<int>& start, const std::vector<int>& columns, int rows) {
  if (start.size() != size_t(rows) + 1 || start.front() != 0 || start.back() != static_cast<int>(columns.size()))
    return false;
  for (size_t b = 0; b + 1 < start.size(); ++b) {
    if (start[b] > start[b + 1]) return false;
    for (int p = start[b]; p < start[b + 1]; ++p)
      if (columns[size_t(p)] < 0 || columns[size_t(p)] >= rows || (p > start[b] && columns[size_t(p) - 1] >= columns[size_t(p)]))
        return false;
  }
  return true;
}

}  // namespace

BlockSparse3::BlockSparse3(std::vector<int> row_start, std::vector<int> columns, std::vector<int> bond_start,
                           std::vector<int> bond_columns)
    : block_rows_(static_cast<int>(row_start.size()) - 1),
      row_start_(std::move(row_start)),
      column_(std::move(columns)),
      value_(9 * column_.size(), 0.0),
      diagonal_(size_t(std::max(block_rows_, 0)), -1),
      bond_start_(std::move(bond_start)),
      bond_column_(std::move(bond_columns)) {
  if (bond_start_.empty()) bond_start_.assign(size_t(block_rows_) + 1, 0);
  if (block_rows_ < 0 || bond_start_.size() != row_start_.size() ||
      !well_formed(row_start_, column_, block_rows_) || !well_formed(bond_start_, bond_column_, block_rows_))
    throw std::logic_error("BlockSparse3: the block pattern is not rows of ascending, distinct columns in range");
  bond_value_.assign(3 * bond_column_.size(), 0.0);
  for (int b = 0; b < block_rows_; ++b) {
    diagonal_[size_t(b)] = static_cast<int>(position(b, b));
    if (diagonal_[size_t(b)] < 0) throw std::logic_error("BlockSparse3: block row " + std::to_string(b) + " has no diagonal block");
    for (int q = bond_start_[size_t(b)]; q < bond_start_[size_t(b) + 1]; ++q)
      if (bond_column_[size_t(q)] == b || position(b, bond_column_[size_t(q)]) >= 0)
        throw std::logic_error("BlockSparse3: a bond block on the diagonal or among the general blocks");
  }
}

long BlockSparse3::position(int I, int J) const {
  const auto first = column_.begin() + row_start_[size_t(I)];
  const auto last = column_.begin() + row_start_[size_t(I) + 1];
  const auto it = std::lower_bound(first, last, J);
  return (it != last && *it == J) ? static_cast<long>(it - column_.begin()) : -1;
}

long BlockSparse3::bond_position(int I, int J) const {
  const auto first = bond_column_.begin() + bond_start_[size_t(I)];
  const auto last = bond_column_.begin() + bond_start_[size_t(I) + 1];
  const auto it = std::lower_bound(first, last, J);
  return (it != last && *it == J) ? static_cast<long>(it - bond_column_.begin()) : -1;
}

void BlockSparse3::add(int I, int J, const Eigen::Matrix3d& block) {
  const long p = position(I, J);
  if (p < 0) throw std::logic_error("BlockSparse3::add: block outside the general pattern");
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(value_.data() + 9 * p) += block;
}

void BlockSparse3::set_bond_value(long q, double k, const Eigen::Vector3d& n) {
  if (!(k >= 0)) throw std::logic_error("BlockSparse3::set_bond_block: a bond block needs k >= 0");
  const double root = std::sqrt(k);
  double* v = bond_value_.data() + 3 * q;
  v[0] = root * n[0], v[1] = root * n[1], v[2] = root * n[2];
}

void BlockSparse3::set_bond_block(int I, int J, double k, const Eigen::Vector3d& n) {
  const long q = bond_position(I, J);
  if (q < 0) throw std::logic_error("BlockSparse3::set_bond_block: not a bond block");
  set_bond_value(q, k, n);
}

void BlockSparse3::add_bond(int I, int J, double k, const Eigen::Vector3d& n) {
  const long q = bond_position(I, J);
  if (q >= 0) return set_bond_value(q, k, n);
  add(I, J, -(k * n * n.transpose()));
}

Eigen::SparseMatrix<double> BlockSparse3::upper() const {
  // H is symmetric, so the upper part of column 3J + c is the lower part of row 3J + c: the
  // blocks (J, I) with I ≤ J, entries (c, r) with 3I + r ≤ 3J + c.
  long nonzeros = 6L * block_rows_;
  for (int J = 0; J < block_rows_; ++J) {
    for (int p = row_start_[size_t(J)]; p < row_start_[size_t(J) + 1]; ++p)
      if (column_[size_t(p)] < J) nonzeros += 9;
    for (int q = bond_start_[size_t(J)]; q < bond_start_[size_t(J) + 1]; ++q)
      if (bond_column_[size_t(q)] < J) nonzeros += 9;
  }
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
  std::vector<std::pair<int, Eigen::Matrix3d>> lower;  // row J's blocks (J, I), I ≤ J, ascending I
  for (int J = 0; J < block_rows_; ++J) {
    lower.clear();
    for_each_block(J, [&](int I, const Eigen::Matrix3d& block) {
      if (I <= J) lower.emplace_back(I, block);
    });
    for (int c = 0; c < 3; ++c) {
      for (const auto& [I, block] : lower)
        for (int r = 0; r < 3 && 3 * I + r <= 3 * J + c; ++r) {
          inner[pos] = 3 * I + r;
          value[pos] = block(c, r);
          ++pos;
        }
      outer[3 * J + c + 1] = pos;
    }
  }
  return m;
}

void BlockSparse3::multiply(const MultiVector& X, MultiVector& Y, Kernel kernel) const {
  Y.resize(X.rows(), X.cols());
  const bool fastest = kernel == Kernel::fastest;
  const Pattern A{row_start_.data(), column_.data(),      value_.data(),
                  bond_start_.data(), bond_column_.data(), bond_value_.data()};
  switch (X.cols()) {
    case 1: multiply_fixed<1>(block_rows_, A, X.data(), Y.data(), fastest); break;
    case 2: multiply_fixed<2>(block_rows_, A, X.data(), Y.data(), fastest); break;
    case 3: multiply_fixed<3>(block_rows_, A, X.data(), Y.data(), fastest); break;
    case 4: multiply_fixed<4>(block_rows_, A, X.data(), Y.data(), fastest); break;
    case 5: multiply_fixed<5>(block_rows_, A, X.data(), Y.data(), fastest); break;
    case 6: multiply_fixed<6>(block_rows_, A, X.data(), Y.data(), fastest); break;
    case 7: multiply_fixed<7>(block_rows_, A, X.data(), Y.data(), fastest); break;
    case 8: multiply_fixed<8>(block_rows_, A, X.data(), Y.data(), fastest); break;  // six strains, a probe, a pad
    default: throw std::invalid_argument("BlockSparse3::multiply: 1 to 8 right-hand sides");
  }
}

Eigen::Matrix3d BlockSparse3::diagonal_block(int b) const {
  const int p = diagonal_[size_t(b)];
  return p >= 0 ? block(p) : Eigen::Matrix3d::Zero();
}

}  // namespace qrl::internal
