// The 3×3 block-sparse matrix on its own (linalg/block_sparse.hpp), against the dense matrix of
// the same springs built independently (spring_blocks.hpp): products for 1 to 8 columns within
// their rounding bound, the AVX2 loop giving the baseline's bits, the upper triangle for CHOLMOD,
// and a malformed pattern refused.
#include "linalg/block_sparse.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include "linalg/spring_blocks.hpp"

namespace qrl::internal {
namespace {

using test::random_columns;

TEST(BlockSparse3, ProductsAreTheDenseProductsWithinTheirRoundingBound) {
  const test::SpringBlocks m = test::spring_blocks({});
  // An entry of H·X is a sum of K = 3·(2·reach + 1) products, and H's own entries carry the
  // rounding of their sums of ≤ 2·reach + 2 terms (and of √k·n squared): each entry is within
  // (K + 2·reach + 5)·u·(A·|X|) of the dense product, A the sums of the terms' absolute values
  // (the standard bound γ_K on a dot product, plus the entries' own error relative to A); twice
  // that as the test's margin.
  const double terms = 3 * 5 + 4 + 5;
  for (int columns = 1; columns <= 8; ++columns) {
    const MultiVector X = random_columns(m.H.rows(), columns, 11 + columns);
    MultiVector Y;
    m.H.multiply(X, Y);
    const Eigen::MatrixXd exact = m.dense * X;
    const Eigen::MatrixXd bound = 2 * terms * test::kUnitRoundOff * (m.absolute * X.cwiseAbs());
    for (Eigen::Index i = 0; i < Y.rows(); ++i)
      for (Eigen::Index j = 0; j < columns; ++j)
        ASSERT_LE(std::abs(Y(i, j) - exact(i, j)), bound(i, j)) << "row " << i << ", column " << j;
  }
}

TEST(BlockSparse3, TheFastestKernelGivesTheBaselinesBits) {
  const test::SpringBlocks m = test::spring_blocks({});
  for (int columns : {1, 3, 4, 8}) {
    const MultiVector X = random_columns(m.H.rows(), columns, 5);
    MultiVector fast, baseline;
    m.H.multiply(X, fast, BlockSparse3::Kernel::fastest);
    m.H.multiply(X, baseline, BlockSparse3::Kernel::baseline);
    EXPECT_EQ(0, std::memcmp(fast.data(), baseline.data(), sizeof(double) * size_t(fast.size())))
        << columns << " columns";
  }
}

TEST(BlockSparse3, UpperTriangleAndDiagonalBlocksAreTheDenseMatrixs) {
  const test::SpringBlocks m = test::spring_blocks({});
  const Eigen::MatrixXd upper = Eigen::MatrixXd(m.H.upper());
  const Eigen::MatrixXd expected = m.dense.triangularView<Eigen::Upper>();
  // Entries are sums of ≤ 2·reach + 2 terms, rounded in either order, and a bond block is
  // (√k·n)(√k·n)ᵀ, not k·n·nᵀ (3 roundings): within 2·(2·reach + 5)·u of A, the terms' absolute sums.
  const Eigen::MatrixXd tolerance = 2 * 9 * test::kUnitRoundOff * m.absolute;
  const Eigen::MatrixXd upper_tolerance = tolerance.triangularView<Eigen::Upper>();
  EXPECT_TRUE(((upper - expected).cwiseAbs().array() <= upper_tolerance.array()).all());
  for (int b = 0; b < m.H.rows() / 3; ++b)
    EXPECT_TRUE(((m.H.diagonal_block(b) - m.dense.block<3, 3>(3 * b, 3 * b)).cwiseAbs().array() <=
                 tolerance.block<3, 3>(3 * b, 3 * b).array())
                    .all())
        << "block " << b;
  EXPECT_EQ(m.H.blocks(), 40 * 5);  // the diagonal and 2·reach neighbours per row
}

TEST(BlockSparse3, AMalformedPatternIsRefused) {
  // Row 0's columns out of order; a column in both lists; a bond block of negative stiffness.
  EXPECT_THROW(BlockSparse3({0, 2, 3}, {1, 0, 1}), std::logic_error);
  EXPECT_THROW(BlockSparse3({0, 1, 2}, {0, 1}, {0, 1, 2}, {0, 0}), std::logic_error);
  BlockSparse3 H({0, 1, 2}, {0, 1}, {0, 1, 2}, {1, 0});
  EXPECT_TRUE(H.is_bond_block(0, 1));
  EXPECT_FALSE(H.is_bond_block(0, 0));
  EXPECT_THROW(H.set_bond_block(0, 1, -1.0, Eigen::Vector3d::UnitX()), std::logic_error);
}

}  // namespace
}  // namespace qrl::internal
