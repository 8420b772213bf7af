// Block CG on its own (linalg/block_cg.hpp), against dense solves of the same matrices: convergence
// with each preconditioner to the promised residual, the energy-norm error estimate above the
// actual error, the Ritz values inside the spectrum of M⁻¹H, the same bits on one and two threads,
// and refusals (negative curvature, an interrupt).
#include "linalg/block_cg.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <memory>
#include <vector>

#include "linalg/spring_blocks.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {
namespace {

using test::random_columns;

// M = I: CG's first direction is the right-hand side itself.
class Identity : public Preconditioner {
 public:
  void apply(const MultiVector& R, MultiVector& Z) const override { Z = R; }
  std::string name() const override { return "identity"; }
};

std::vector<int> aggregates_of_four(int particles) {
  std::vector<int> aggregate;
  for (int b = 0; b < particles; ++b) aggregate.push_back(b / 4);
  return aggregate;
}

TEST(BlockCg, ReachesThePromisedResidualWithEachPreconditioner) {
  const test::SpringBlocks m = test::spring_blocks({});
  const MultiVector B = random_columns(m.H.rows(), 3, 1);
  const Eigen::MatrixXd exact = m.dense.ldlt().solve(Eigen::MatrixXd(B));
  const double kappa = test::condition_number(m.dense);
  std::vector<std::unique_ptr<Preconditioner>> preconditioners;
  preconditioners.push_back(std::make_unique<Jacobi>(m.H));
  preconditioners.push_back(std::make_unique<BlockJacobi>(m.H));
  preconditioners.push_back(std::make_unique<TwoLevel>(m.H, aggregates_of_four(40), 10));
  for (const auto& M : preconditioners) {
    BlockCgOptions options;
    options.tolerance = 1e-11;
    BlockCgReport report;
    const MultiVector X = block_cg(m.H, *M, B, options, &report);
    EXPECT_TRUE(report.converged) << M->name();
    for (Eigen::Index j = 0; j < B.cols(); ++j) {
      EXPECT_LE(report.residuals[size_t(j)], options.tolerance) << M->name();
      // The true residual departs from the recurrence's by the products' rounding, a few
      // n·u·‖H‖·‖x‖ (Greenbaum 1997); the error is then at most κ times the relative residual.
      const Eigen::VectorXd r = Eigen::VectorXd(B.col(j)) - m.dense * Eigen::VectorXd(X.col(j));
      const double drift = 10 * double(m.H.rows()) * test::kUnitRoundOff * m.dense.norm() * exact.col(j).norm();
      EXPECT_LE(r.norm(), options.tolerance * B.col(j).norm() + drift) << M->name();
      EXPECT_LE((Eigen::VectorXd(X.col(j)) - exact.col(j)).norm(),
                kappa * (options.tolerance + drift / B.col(j).norm()) * exact.col(j).norm())
          << M->name();
    }
  }
}

// What the energy control promises: the energy identity b·x − b·x_k = ‖x − x_k‖²_H holds for the
// reported b·x_k, and the estimate static_stiffness takes, the larger of CG's geometric tail and
// the true residual's rᵀM⁻¹r / λ_min (λ_min Lanczos's smallest Ritz value), is above the actual
// error. The tail alone is not: on these rings it falls 24–240× below the error when CG stops
// on it (a plateau extrapolated as fast convergence), which is why static_stiffness never uses
// it alone.
TEST(BlockCg, TheEnergyEstimateStaticStiffnessTakesIsAboveTheActualError) {
  test::SpringBlocksOptions contrast;
  contrast.stiff_every = 5;
  contrast.contrast = 1e3;
  for (const auto& options : {test::SpringBlocksOptions{}, contrast}) {
    const test::SpringBlocks m = test::spring_blocks(options);
    const MultiVector B = random_columns(m.H.rows(), 2, 2);
    const Eigen::MatrixXd exact = m.dense.ldlt().solve(Eigen::MatrixXd(B));
    const BlockJacobi M(m.H);
    for (double target : {1e-4, 1e-8}) {
      BlockCgOptions cg;
      cg.tolerance = 1e-2;  // met early: the energy target decides when it stops
      cg.energy_tolerance = target;
      for (Eigen::Index j = 0; j < B.cols(); ++j) cg.energy_offset.push_back(0.0);
      BlockCgReport report;
      const MultiVector X = block_cg(m.H, M, B, cg, &report);
      MultiVector HX, Z;
      m.H.multiply(X, HX);
      const MultiVector residual = B - HX;
      M.apply(residual, Z);
      for (Eigen::Index j = 0; j < B.cols(); ++j) {
        const Eigen::VectorXd e = exact.col(j) - Eigen::VectorXd(X.col(j));
        const double actual = e.dot(m.dense * e), bx = B.col(j).dot(exact.col(j));
        const double residual_bound = residual.col(j).dot(Z.col(j)) / report.ritz_min;
        EXPECT_LE(actual, std::max(report.error_energy[size_t(j)], residual_bound))
            << "target " << target << ", column " << j;
        // The identity, in finite precision to the recurrence's drift: ~n·u·κ·b·x (1e-9 here).
        EXPECT_NEAR(bx - report.solution_energy[size_t(j)], actual, 1e-9 * bx) << "target " << target;
      }
    }
  }
}

TEST(BlockCg, RitzValuesLieInsideTheSpectrumOfThePreconditionedMatrix) {
  const test::SpringBlocks m = test::spring_blocks({});
  const Jacobi M(m.H);
  BlockCgOptions options;
  options.tolerance = 1e-10;
  BlockCgReport report;
  block_cg(m.H, M, random_columns(m.H.rows(), 1, 3), options, &report);
  // The spectrum of M⁻¹H is that of D^-½·H·D^-½ (D the diagonal): symmetric, so its Ritz values
  // from the Lanczos tridiagonal lie within its extreme eigenvalues (rounding aside: 1e-8).
  const Eigen::VectorXd d = m.dense.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::VectorXd lambda =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(d.asDiagonal() * m.dense * d.asDiagonal()).eigenvalues();
  EXPECT_GE(report.ritz_min, lambda.minCoeff() * (1 - 1e-8));
  EXPECT_LE(report.ritz_max, lambda.maxCoeff() * (1 + 1e-8));
  EXPECT_LT(report.ritz_min, report.ritz_max);
}

TEST(BlockCg, GivesTheSameBitsOnOneAndTwoThreads) {
  // 9 000 particles: 27 000 rows, past the sizes at which the products, the preconditioner and
  // the vector updates go parallel (8 192 block rows, 6 chunks of 4 096 rows).
  test::SpringBlocksOptions options;
  options.particles = 9000;
  options.ground = 1.0;  // well conditioned: 34 iterations (a ring is slow to converge)
  options.dense = false;
  const test::SpringBlocks m = test::spring_blocks(options);
  const MultiVector B = random_columns(m.H.rows(), 4, 4);
  const BlockJacobi M(m.H);
  BlockCgOptions cg;
  cg.tolerance = 1e-10;
  MultiVector X[2];
  const int threads = omp_get_max_threads();
  for (int t : {1, 2}) {
    omp_set_num_threads(t);
    BlockCgReport report;
    X[t - 1] = block_cg(m.H, M, B, cg, &report);
    EXPECT_TRUE(report.converged);
  }
  omp_set_num_threads(threads);
  EXPECT_EQ(0, std::memcmp(X[0].data(), X[1].data(), sizeof(double) * size_t(X[0].size())));
}

TEST(BlockCg, NegativeCurvatureIsRefusedAsAnInstability) {
  test::SpringBlocksOptions options;
  options.ground = -0.05;
  const test::SpringBlocks m = test::spring_blocks(options);
  // A uniform translation: H·t = ground·t, so its curvature is negative at the first step.
  MultiVector B = MultiVector::Zero(m.H.rows(), 1);
  for (Eigen::Index b = 0; b < m.H.rows() / 3; ++b) B(3 * b, 0) = 1;
  BlockCgReport report;
  EXPECT_THROW(block_cg(m.H, Identity(), B, BlockCgOptions{}, &report), UnstableLattice);
}

TEST(BlockCg, AZeroRightHandSideGivesZeroAndAnInterruptStops) {
  const test::SpringBlocks m = test::spring_blocks({});
  const Jacobi M(m.H);
  BlockCgReport report;
  const MultiVector X = block_cg(m.H, M, MultiVector::Zero(m.H.rows(), 2), BlockCgOptions{}, &report);
  EXPECT_TRUE(report.converged);
  EXPECT_EQ(X.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(report.iterations[0], 0);
  BlockCgOptions stop;
  stop.interrupt = [] { return true; };
  EXPECT_THROW(block_cg(m.H, M, random_columns(m.H.rows(), 1, 5), stop, &report), Interrupted);
}

}  // namespace
}  // namespace qrl::internal
