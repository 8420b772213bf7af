// The CHOLMOD wrapper on its own (linalg/cholmod_factor.hpp), against dense Eigen solves of the
// same matrices: solves with either ordering, the two-halves solve giving each half's bits, rank-one
// downdates and updates against a factorisation of the modified matrix, and refusals of a matrix
// or a downdate that is not positive definite.
#include "linalg/cholmod_factor.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <utility>
#include <vector>

#include "linalg/spring_blocks.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {
namespace {

using test::random_columns;

// The forward error of a backward-stable solve: ‖x − x̂‖/‖x‖ ≤ c·n·u·κ(A) (Cholesky, Higham
// ch. 10, with c a small constant); c = 10 here, against the dense solution, which is bounded so
// too, hence the factor 2.
double solve_tolerance(const Eigen::MatrixXd& A) {
  return 2 * 10 * static_cast<double>(A.rows()) * test::kUnitRoundOff * test::condition_number(A);
}

void expect_solves(const CholmodFactor& factor, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::MatrixXd x = factor.solve(B);
  const Eigen::MatrixXd exact = A.ldlt().solve(B);
  for (Eigen::Index j = 0; j < B.cols(); ++j)
    EXPECT_LE((x.col(j) - exact.col(j)).norm(), solve_tolerance(A) * exact.col(j).norm()) << "column " << j;
}

TEST(CholmodFactor, SolvesAsTheDenseFactorWithEitherOrdering) {
  const test::SpringBlocks m = test::spring_blocks({});
  const Eigen::MatrixXd B = random_columns(m.dense.rows(), 3, 1);
  for (Ordering ordering : {Ordering::metis, Ordering::amd}) {
    const CholmodFactor factor(m.H.upper(), ordering);
    expect_solves(factor, m.dense, B);
    // L holds A's pattern (permuted) and its fill: at least the entries of A's triangle.
    EXPECT_GE(factor.statistics().factor_nonzeros, static_cast<double>(m.H.upper().nonZeros()));
  }
}

// The memory estimate asks the analysis alone (qrl/memory.hpp): it must announce the factor that
// the factorisation then computes — the same entries, and storage for at least each of them.
TEST(CholmodFactor, TheAnalysisGivesTheFactorsSize) {
  test::SpringBlocksOptions options;
  options.particles = 400;
  options.reach = 4;
  options.dense = false;
  const test::SpringBlocks m = test::spring_blocks(options);
  for (Ordering ordering : {Ordering::metis, Ordering::amd}) {
    const FactorSize size = analyse_factor_size(m.H.upper(), ordering);
    const CholmodFactor factor(m.H.upper(), ordering);
    EXPECT_EQ(size.entries, factor.statistics().factor_nonzeros);
    EXPECT_GE(size.bytes, 8 * size.entries);
  }
}

TEST(CholmodFactor, SolvesUnderStiffnessContrast) {
  test::SpringBlocksOptions options;
  options.stiff_every = 4;
  options.contrast = 1e6;
  const test::SpringBlocks m = test::spring_blocks(options);
  const CholmodFactor factor(m.H.upper(), Ordering::metis);
  expect_solves(factor, m.dense, random_columns(m.dense.rows(), 2, 2));
}

TEST(CholmodFactor, TheTwoHalvesSolveGivesEachHalfsBits) {
  const test::SpringBlocks m = test::spring_blocks({});
  const CholmodFactor factor(m.H.upper(), Ordering::metis);
  const Eigen::MatrixXd B = random_columns(m.dense.rows(), 5, 3);
  const Eigen::MatrixXd both = factor.solve_in_halves(B);
  const Eigen::MatrixXd first = factor.solve(B.leftCols(2)), second = factor.solve(B.rightCols(3));
  EXPECT_EQ(0, std::memcmp(both.leftCols(2).data(), first.data(), sizeof(double) * size_t(first.size())));
  EXPECT_EQ(0, std::memcmp(both.rightCols(3).data(), second.data(), sizeof(double) * size_t(second.size())));
}

// c: a spring's √k·g, g = (e_i − e_j) ⊗ n, as (row, value) entries.
std::vector<std::pair<int, double>> spring_column(int i, int j, double k, const Eigen::Vector3d& n) {
  std::vector<std::pair<int, double>> c;
  for (int x = 0; x < 3; ++x) c.emplace_back(3 * i + x, std::sqrt(k) * n(x)), c.emplace_back(3 * j + x, -std::sqrt(k) * n(x));
  return c;
}

Eigen::MatrixXd outer(const std::vector<std::pair<int, double>>& c, Eigen::Index n) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  for (const auto& [row, value] : c) v(row) = value;
  return v * v.transpose();
}

TEST(CholmodFactor, RankOneDowndatesAndUpdatesSolveAsTheModifiedMatrix) {
  const test::SpringBlocks m = test::spring_blocks({});
  CholmodFactor factor(m.H.upper(), Ordering::metis);
  Eigen::MatrixXd A = m.dense;
  const Eigen::MatrixXd B = random_columns(A.rows(), 2, 4);
  // Two downdates, then an update. Each downdate takes at most k·|g|² = 2k = 0.02 off an
  // eigenvalue, and the ground springs keep every eigenvalue ≥ 0.05: A stays positive definite.
  const auto first = spring_column(3, 4, 0.01, Eigen::Vector3d(1, 2, 2) / 3);
  const auto second = spring_column(10, 12, 0.01, Eigen::Vector3d(0, 0.6, 0.8));
  factor.modify(first, false);
  A -= outer(first, A.rows());
  expect_solves(factor, A, B);
  factor.modify(second, false);
  A -= outer(second, A.rows());
  const auto back = spring_column(3, 4, 2.5, Eigen::Vector3d(1, 2, 2) / 3);
  factor.modify(back, true);
  A += outer(back, A.rows());
  expect_solves(factor, A, B);
}

TEST(CholmodFactor, ADowndateThatLeavesTheMatrixIndefiniteIsRefused) {
  const test::SpringBlocks m = test::spring_blocks({});
  // A − t²·e_r·e_rᵀ is indefinite once t² > 1/(A⁻¹)_rr, and 1/(A⁻¹)_rr ≤ A_rr: t² = 2·A_rr is
  // past it. cholmod_updown itself says CHOLMOD_OK here (its LDLᵀ then has a pivot ≤ 0): the
  // wrapper checks the pivots.
  for (int row : {0, 37, 119}) {
    CholmodFactor factor(m.H.upper(), Ordering::metis);
    EXPECT_THROW(factor.modify({{row, std::sqrt(2 * m.dense(row, row))}}, false), UnstableLattice) << "row " << row;
  }
}

TEST(CholmodFactor, AMatrixThatIsNotPositiveDefiniteIsRefused) {
  test::SpringBlocksOptions options;
  options.ground = -0.05;  // the translations have negative energy
  const test::SpringBlocks m = test::spring_blocks(options);
  EXPECT_THROW(CholmodFactor(m.H.upper(), Ordering::metis), UnstableLattice);
  EXPECT_THROW(CholmodFactor(test::upper_of(m.dense), Ordering::amd), UnstableLattice);
}

}  // namespace
}  // namespace qrl::internal
