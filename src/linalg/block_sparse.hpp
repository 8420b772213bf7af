#pragma once
// A symmetric matrix stored as full 3×3 blocks in block-compressed rows (BSR), the natural form of
// a particle Hessian: one index per block instead of nine, and each block's values contiguous.
// Products with a few right-hand sides at once stream the matrix once for all of them.
//
// Both triangles are stored. Storing the upper one alone would halve the memory, but a product
// then reads the blocks left of the diagonal through a transposed index, scattered over the
// matrix instead of streamed: measured N = 20, 8 columns, 18.4 ms per product against 7.1 ms
// (a scatter of those products instead would make the sums depend on how rows are split among
// threads).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace qrl::internal {

// n×m dense block of vectors, row-major so that the m values of one unknown are adjacent.
using MultiVector = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class BlockSparse3 {
 public:
  BlockSparse3() = default;
  // An all-zero matrix with a given block pattern. Block row b holds
  //   general blocks at the block columns columns[row_start[b] .. row_start[b + 1]), its
  //     diagonal among them, and
  //   bond blocks at bond_columns[bond_start[b] .. bond_start[b + 1]): blocks −k·n nᵀ that one
  //     bond of stiffness k ≥ 0 alone makes (most blocks of a lattice Hessian), stored as
  //     w = √k·n, 3 doubles instead of 9 (N = 20: 40 MB instead of 99 MB; N = 60: 1.0 GB instead
  //     of 2.5 GB), and multiplied as the rank-one product −w (wᵀx),
  // each list sorted ascending, a column in one list only. Throws std::logic_error otherwise.
  BlockSparse3(std::vector<int> row_start, std::vector<int> columns, std::vector<int> bond_start = {},
               std::vector<int> bond_columns = {});

  // Adds `block` at general block (I, J), which must be in the pattern.
  void add(int I, int J, const Eigen::Matrix3d& block);
  // Whether (I, J) is a bond block; sets it to −k·n nᵀ (k ≥ 0: the bond's stiffness, n: its unit
  // direction). A bond block is set once. Throws std::logic_error for k < 0 (such a bond's blocks
  // are general ones).
  bool is_bond_block(int I, int J) const { return bond_position(I, J) >= 0; }
  void set_bond_block(int I, int J, double k, const Eigen::Vector3d& n);
  // A bond's off-diagonal term −k·n nᵀ at (I, J): the bond block there when (I, J) is one, else
  // added to the general block (one lookup for the common case, the bond block).
  void add_bond(int I, int J, double k, const Eigen::Vector3d& n);

  // The upper triangle as a compressed column-major scalar matrix (what CHOLMOD takes). Throws
  // qrl::InvalidInput if it has more entries than 32-bit sparse indices allow.
  Eigen::SparseMatrix<double> upper() const;

  Eigen::Index rows() const { return 3 * static_cast<Eigen::Index>(block_rows_); }
  // Nonzero 3×3 blocks of the matrix, general and bond blocks.
  long blocks() const { return static_cast<long>(column_.size() + bond_column_.size()); }

  // Y = A·X (1 to 8 columns); threaded over block rows; each row is summed in a fixed order, so
  // the result does not depend on the thread count. `fastest` takes the AVX2 loop where the
  // processor has it, `baseline` never (the tests' check that both give the same bits).
  enum class Kernel { fastest, baseline };
  void multiply(const MultiVector& X, MultiVector& Y, Kernel kernel = Kernel::fastest) const;

  // The diagonal 3×3 block of block row b.
  Eigen::Matrix3d diagonal_block(int b) const;

  // Calls f(column, block) for each block of block row b, in ascending column order.
  template <class F>
  void for_each_block(int b, F&& f) const {
    int p = row_start_[size_t(b)], q = bond_start_[size_t(b)];
    const int p_end = row_start_[size_t(b) + 1], q_end = bond_start_[size_t(b) + 1];
    while (p < p_end || q < q_end) {
      if (q == q_end || (p < p_end && column_[size_t(p)] < bond_column_[size_t(q)])) {
        f(column_[size_t(p)], block(p));
        ++p;
      } else {
        f(bond_column_[size_t(q)], bond_block(q));
        ++q;
      }
    }
  }

 private:
  long position(int I, int J) const;       // index of general block (I, J), −1 if none
  long bond_position(int I, int J) const;  // index of bond block (I, J), −1 if none
  void set_bond_value(long position, double k, const Eigen::Vector3d& n);  // w = √k·n
  Eigen::Matrix3d block(long position) const {
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(value_.data() + 9 * position);
  }
  // −w wᵀ.
  Eigen::Matrix3d bond_block(long position) const {
    const double* v = bond_value_.data() + 3 * position;
    const Eigen::Vector3d w(v[0], v[1], v[2]);
    return -w * w.transpose();
  }

  int block_rows_ = 0;
  std::vector<int> row_start_;     // block_rows_ + 1
  std::vector<int> column_;        // block column of each general block
  std::vector<double> value_;      // 9 per general block, row-major
  std::vector<int> diagonal_;      // position of each row's diagonal block
  std::vector<int> bond_start_;    // block_rows_ + 1
  std::vector<int> bond_column_;   // block column of each bond block
  std::vector<double> bond_value_; // 3 per bond block: w = √k·n
};

}  // namespace qrl::internal
