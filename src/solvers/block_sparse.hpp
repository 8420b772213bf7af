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
  // From the upper triangle of a symmetric matrix whose dimension is a multiple of 3.
  static BlockSparse3 from_upper(const Eigen::SparseMatrix<double>& upper);

  Eigen::Index rows() const { return 3 * static_cast<Eigen::Index>(block_rows_); }
  long blocks() const { return static_cast<long>(column_.size()); }

  // Y = A·X; threaded over block rows; each row is summed in a fixed order, so the result does
  // not depend on the thread count.
  void multiply(const MultiVector& X, MultiVector& Y) const;

  // The diagonal 3×3 block of block row b.
  Eigen::Matrix3d diagonal_block(int b) const;

 private:
  int block_rows_ = 0;
  std::vector<int> row_start_;  // block_rows_ + 1
  std::vector<int> column_;     // block column of each block
  std::vector<double> value_;   // 9 per block, row-major
  std::vector<int> diagonal_;   // position of each row's diagonal block
};

}  // namespace qrl::internal
