#pragma once
// A symmetric matrix stored as full 3×3 blocks in block-compressed rows (BSR), the natural form of
// a particle Hessian: one index per block instead of nine, and each block's values contiguous.
// Products with a few right-hand sides at once stream the matrix once for all of them.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace qrl::internal {

// n×m dense block of vectors, row-major so that the m values of one unknown are adjacent.
using MultiVector = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class BlockSparse3 {
 public:
  BlockSparse3() = default;
  // An all-zero matrix with a given block pattern: block row b holds the block columns
  // columns[row_start[b] .. row_start[b + 1]), sorted ascending, its diagonal among them.
  BlockSparse3(std::vector<int> row_start, std::vector<int> columns);

  // Adds `block` at block (I, J), which must be in the pattern.
  void add(int I, int J, const Eigen::Matrix3d& block);

  // The upper triangle as a compressed column-major scalar matrix (what CHOLMOD takes). Throws
  // qrl::InvalidInput if it has more entries than 32-bit sparse indices allow.
  Eigen::SparseMatrix<double> upper() const;

  Eigen::Index rows() const { return 3 * static_cast<Eigen::Index>(block_rows_); }
  long blocks() const { return static_cast<long>(column_.size()); }

  // Y = A·X; threaded over block rows; each row is summed in a fixed order, so the result does
  // not depend on the thread count.
  void multiply(const MultiVector& X, MultiVector& Y) const;

  // The diagonal 3×3 block of block row b.
  Eigen::Matrix3d diagonal_block(int b) const;

  // Calls f(column, values) for each block of block row b; values: 9 doubles, row-major.
  template <class F>
  void for_each_block(int b, F&& f) const {
    for (int p = row_start_[size_t(b)]; p < row_start_[size_t(b) + 1]; ++p)
      f(column_[size_t(p)], value_.data() + 9 * static_cast<size_t>(p));
  }

 private:
  long position(int I, int J) const;  // index of block (I, J), −1 if not in the pattern

  int block_rows_ = 0;
  std::vector<int> row_start_;  // block_rows_ + 1
  std::vector<int> column_;     // block column of each block
  std::vector<double> value_;   // 9 per block, row-major
  std::vector<int> diagonal_;   // position of each row's diagonal block
};

}  // namespace qrl::internal
