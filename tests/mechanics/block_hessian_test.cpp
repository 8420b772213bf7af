// The Hessian that mechanics assembles into linalg's block matrix (linalg/block_sparse.hpp): its
// products against a dense product of the same blocks, the AVX2 loop against the baseline bit for
// bit, the rank-one bond blocks against the general form, and its upper triangle for CHOLMOD
// against the dense matrix.
#include "linalg/block_sparse.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <utility>

#include "mechanics/linear_response.hpp"
#include "mechanics/random_network.hpp"
#include "mechanics/spring_system.hpp"

namespace qrl::internal {
namespace {

// H of a small random network with angle springs (general blocks) and bonds alone (bond blocks),
// particle 0 fixed, and its dense form from for_each_block.
struct Fixture {
  BlockSparse3 H;
  Eigen::MatrixXd dense;
};

// negative: bonds of negative stiffness among them (general blocks, not rank-one ones).
Fixture make_fixture(int angles, bool negative = false) {
  qrl::test::RandomNetworkOptions options;
  options.particles = 40;
  options.angles = angles;
  SpringSystem system = make_spring_system(qrl::test::random_network(options));
  if (negative)
    for (std::size_t s = 0; s < system.bonds.size(); s += 7) system.bonds[s].stiffness *= -0.5;
  Fixture f;
  f.H = assemble_hessian_blocks(system, 0);
  const Eigen::Index n = f.H.rows();
  f.dense = Eigen::MatrixXd::Zero(n, n);
  for (int b = 0; b < n / 3; ++b)
    f.H.for_each_block(b, [&](int J, const Eigen::Matrix3d& block) { f.dense.block<3, 3>(3 * b, 3 * J) += block; });
  return f;
}

TEST(BlockSparse3, ProductsMatchTheDenseMatrixForOneToEightColumns) {
  for (const auto& [angles, negative] : {std::pair{0, false}, std::pair{30, false}, std::pair{0, true}}) {
    const Fixture f = make_fixture(angles, negative);
    // Rounding of a row sum of ~20 blocks of size ~1: a few ulps of the row's magnitude.
    const double tolerance = 1e-13 * f.dense.cwiseAbs().maxCoeff();
    for (int m = 1; m <= 8; ++m) {
      const MultiVector X = MultiVector::Random(f.H.rows(), m);
      MultiVector Y;
      f.H.multiply(X, Y);
      const Eigen::MatrixXd expected = f.dense * Eigen::MatrixXd(X);
      EXPECT_LE((Eigen::MatrixXd(Y) - expected).cwiseAbs().maxCoeff(), tolerance * X.cwiseAbs().maxCoeff())
          << m << " columns, " << angles << " angle springs" << (negative ? ", negative bonds" : "");
    }
  }
}

TEST(BlockSparse3, TheFastestKernelGivesTheBaselinesBits) {
  const Fixture f = make_fixture(30);
  for (int m = 1; m <= 8; ++m) {
    const MultiVector X = MultiVector::Random(f.H.rows(), m);
    MultiVector fastest, baseline;
    f.H.multiply(X, fastest, BlockSparse3::Kernel::fastest);
    f.H.multiply(X, baseline, BlockSparse3::Kernel::baseline);
    EXPECT_TRUE(fastest == baseline) << m << " columns";
  }
}

TEST(BlockSparse3, BondBlocksHoldWhatTheGeneralFormHolds) {
  // A pattern with one general and one bond block per off-diagonal pair: the bond block set
  // from (k, n) is −k·n nᵀ (stored as √k·n: equal to a few ulps) and multiplies as the general
  // block with those entries does.
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  const double k = 1.75;
  BlockSparse3 bonds({0, 1, 2}, {0, 1}, {0, 1, 2}, {1, 0});
  BlockSparse3 general({0, 2, 4}, {0, 1, 0, 1});
  const Eigen::Matrix3d diagonal = k * n * n.transpose() + Eigen::Matrix3d::Identity();
  for (int b = 0; b < 2; ++b) {
    bonds.add(b, b, diagonal);
    general.add(b, b, diagonal);
    bonds.set_bond_block(b, 1 - b, k, n);
    general.add(b, 1 - b, -(k * n) * n.transpose());
  }
  EXPECT_TRUE(bonds.is_bond_block(0, 1));
  EXPECT_FALSE(bonds.is_bond_block(0, 0));
  EXPECT_EQ(bonds.blocks(), 4);
  const MultiVector X = MultiVector::Random(6, 3);
  MultiVector a, b;
  bonds.multiply(X, a);
  general.multiply(X, b);
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-15 * X.cwiseAbs().maxCoeff() * 4);
  EXPECT_LE((Eigen::MatrixXd(bonds.upper()) - Eigen::MatrixXd(general.upper())).cwiseAbs().maxCoeff(), 4e-15 * k);
  EXPECT_THROW(BlockSparse3({0, 1, 2}, {0, 1}, {0, 1, 1}, {0}), std::logic_error);  // a bond block on the diagonal
  EXPECT_THROW(bonds.set_bond_block(0, 1, -1.0, n), std::logic_error);  // √k: only k >= 0
}

TEST(BlockSparse3, UpperTriangleIsTheDenseMatrixsUpperPart) {
  for (const int angles : {0, 30}) {
    const Fixture f = make_fixture(angles);
    const Eigen::MatrixXd upper = Eigen::MatrixXd(f.H.upper());
    const Eigen::MatrixXd expected = f.dense.triangularView<Eigen::Upper>();
    // The upper triangle is read from the lower blocks' transposes: equal to the dense upper
    // part up to H's own asymmetry in the last bits.
    EXPECT_LE((upper - expected).cwiseAbs().maxCoeff(), 1e-15 * 8 * f.dense.cwiseAbs().maxCoeff()) << angles;
  }
}

}  // namespace
}  // namespace qrl::internal
