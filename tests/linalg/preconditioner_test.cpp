// The preconditioners on their own (linalg/preconditioner.hpp), each against its dense definition
// applied to the same right-hand sides: Jacobi the inverse diagonal, block Jacobi the inverse
// diagonal blocks, two-level the smoother plus P·(PᵀHP)⁻¹·Pᵀ, with strong groups solved exactly
// and kept whole in one aggregate; and a coarse matrix that is not positive definite refused.
#include "linalg/preconditioner.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "linalg/spring_blocks.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {
namespace {

using test::random_columns;

// Z against the dense M⁻¹·R, column by column: solves of systems of condition κ (the largest of
// the blocks solved) are within c·n·u·κ of their exact values (Higham ch. 10; c = 10, n the
// largest system), the dense reference likewise: twice that, relative to the column's norm.
void expect_applies(const Preconditioner& M, const Eigen::MatrixXd& inverse, const MultiVector& R, double kappa,
                    double n) {
  MultiVector Z;
  M.apply(R, Z);
  const Eigen::MatrixXd exact = inverse * R;
  const double tolerance = 2 * 10 * n * test::kUnitRoundOff * kappa;
  for (Eigen::Index j = 0; j < R.cols(); ++j)
    EXPECT_LE((Z.col(j) - exact.col(j)).norm(), tolerance * exact.col(j).norm()) << M.name() << ", column " << j;
}

// The block-diagonal inverse: the inverse of each 3×3 diagonal block, or of each group's rows of A
// (couplings to other rows dropped) where `groups` holds them.
Eigen::MatrixXd block_diagonal_inverse(const Eigen::MatrixXd& A, const std::vector<std::vector<int>>& groups,
                                       double* kappa) {
  const Eigen::Index n = A.rows() / 3;
  std::vector<std::vector<int>> blocks(groups);
  std::vector<char> grouped(size_t(n), 0);
  for (const auto& g : groups)
    for (int b : g) grouped[size_t(b)] = 1;
  for (int b = 0; b < n; ++b)
    if (!grouped[size_t(b)]) blocks.push_back({b});
  Eigen::MatrixXd inverse = Eigen::MatrixXd::Zero(A.rows(), A.cols());
  *kappa = 1;
  for (const auto& rows : blocks) {
    std::vector<Eigen::Index> index;
    for (int b : rows)
      for (int x = 0; x < 3; ++x) index.push_back(3 * b + x);
    const auto size = static_cast<Eigen::Index>(index.size());
    Eigen::MatrixXd sub(size, size);
    for (Eigen::Index r = 0; r < size; ++r)
      for (Eigen::Index c = 0; c < size; ++c) sub(r, c) = A(index[size_t(r)], index[size_t(c)]);
    *kappa = std::max(*kappa, test::condition_number(sub));
    const Eigen::MatrixXd sub_inverse = sub.ldlt().solve(Eigen::MatrixXd::Identity(size, size));
    for (Eigen::Index r = 0; r < size; ++r)
      for (Eigen::Index c = 0; c < size; ++c) inverse(index[size_t(r)], index[size_t(c)]) = sub_inverse(r, c);
  }
  return inverse;
}

// P: 3n × 3a, P(3i + x, 3·aggregate[i] + x) = 1.
Eigen::MatrixXd prolongation(const std::vector<int>& aggregate, int aggregates) {
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(3 * Eigen::Index(aggregate.size()), 3 * aggregates);
  for (size_t i = 0; i < aggregate.size(); ++i)
    for (int x = 0; x < 3; ++x) P(3 * Eigen::Index(i) + x, 3 * aggregate[i] + x) = 1;
  return P;
}

TEST(Jacobi, IsTheInverseDiagonal) {
  const test::SpringBlocks m = test::spring_blocks({});
  const Eigen::MatrixXd inverse = m.dense.diagonal().cwiseInverse().asDiagonal();
  expect_applies(Jacobi(m.H), inverse, random_columns(m.dense.rows(), 3, 1), 1, 1);
}

TEST(BlockJacobi, IsTheInverseOfEachDiagonalBlock) {
  const test::SpringBlocks m = test::spring_blocks({});
  double kappa = 0;
  const Eigen::MatrixXd inverse = block_diagonal_inverse(m.dense, {}, &kappa);
  expect_applies(BlockJacobi(m.H), inverse, random_columns(m.dense.rows(), 4, 2), kappa, 3);
}

TEST(TwoLevel, IsTheSmootherPlusTheCoarseCorrection) {
  const test::SpringBlocks m = test::spring_blocks({});
  std::vector<int> aggregate;
  for (int b = 0; b < 40; ++b) aggregate.push_back(b / 4);
  double kappa = 0;
  const Eigen::MatrixXd P = prolongation(aggregate, 10);
  const Eigen::MatrixXd coarse = P.transpose() * m.dense * P;
  const Eigen::MatrixXd inverse = block_diagonal_inverse(m.dense, {}, &kappa) + P * coarse.ldlt().solve(P.transpose());
  const TwoLevel M(m.H, aggregate, 10);
  EXPECT_EQ(M.coarse_unknowns(), 30);
  EXPECT_EQ(M.grouped_rows(), 0);
  expect_applies(M, inverse, random_columns(m.dense.rows(), 3, 3), std::max(kappa, test::condition_number(coarse)),
                 30);
}

TEST(TwoLevel, SolvesStrongGroupsExactlyAndKeepsEachInOneAggregate) {
  test::SpringBlocksOptions options;
  options.stiff_every = 3;  // particles 0–1, 3–4, … joined ×1e6
  const test::SpringBlocks m = test::spring_blocks(options);
  // Aggregates of 4 particles cut the groups 3–4 (aggregates 0, 1), 15–16 and 27–28 (particle 39's
  // spring to 0 is not stiffened): each must be moved whole into its first row's aggregate.
  std::vector<int> aggregate, whole;
  for (int b = 0; b < 40; ++b) aggregate.push_back(b / 4);
  whole = aggregate;
  for (const auto& g : m.strong_groups)
    for (int b : g) whole[size_t(b)] = whole[size_t(g.front())];
  double kappa = 0;
  const Eigen::MatrixXd P = prolongation(whole, 10);
  const Eigen::MatrixXd coarse = P.transpose() * m.dense * P;
  const Eigen::MatrixXd inverse =
      block_diagonal_inverse(m.dense, m.strong_groups, &kappa) + P * coarse.ldlt().solve(P.transpose());
  const TwoLevel M(m.H, aggregate, 10, m.strong_groups);
  EXPECT_EQ(M.grouped_rows(), 2 * static_cast<long>(m.strong_groups.size()));
  expect_applies(M, inverse, random_columns(m.dense.rows(), 2, 4), std::max(kappa, test::condition_number(coarse)),
                 30);
}

TEST(TwoLevel, ACoarseMatrixThatIsNotPositiveDefiniteIsRefused) {
  test::SpringBlocksOptions options;
  options.ground = -0.05;  // uniform translations have negative energy, and P holds them
  const test::SpringBlocks m = test::spring_blocks(options);
  std::vector<int> aggregate;
  for (int b = 0; b < 40; ++b) aggregate.push_back(b / 8);
  EXPECT_THROW(TwoLevel(m.H, aggregate, 5), UnstableLattice);
}

TEST(SpatialAggregates, CoverEveryParticleWithBoxesOfAboutTheAskedSize) {
  std::vector<Eigen::Vector3d> positions;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 6; ++y)
      for (int z = 0; z < 6; ++z) positions.emplace_back(x + 0.5, y + 0.5, z - 5.5);  // z wraps
  int aggregates = 0;
  const std::vector<int> aggregate = spatial_aggregates(positions, Eigen::Vector3d(6, 6, 6), 8, &aggregates);
  EXPECT_EQ(aggregates, 27);  // a 3×3×3 grid of 2×2×2 boxes
  std::vector<int> count(size_t(aggregates), 0);
  for (int a : aggregate) {
    ASSERT_GE(a, 0);
    ASSERT_LT(a, aggregates);
    ++count[size_t(a)];
  }
  for (int c : count) EXPECT_EQ(c, 8);
}

}  // namespace
}  // namespace qrl::internal
