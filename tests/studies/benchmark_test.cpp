// qrl-bench's cases in process: every route agrees with CHOLMOD on a small lattice, and the
// rules that skip and score a case.
#include "studies/benchmark.hpp"

#include <gtest/gtest.h>

#include <string>

#include "qrl/error.hpp"

namespace {

using namespace qrl::internal;

TEST(Benchmark, EveryRouteAgreesWithCholmod) {
  qrl::QrlParameters p;
  p.cells = 3;
  const BenchMeasurement ref = measure_bench_case(p, "cholmod-metis", 1e-6);
  EXPECT_EQ(ref.particles, 108);
  EXPECT_GT(ref.bonds, 0);
  EXPECT_EQ(ref.angles, 0);
  EXPECT_GT(ref.result.diagnostics.factor_nonzeros, 0);
  for (const std::string solver : {"cholmod-amd", "cg-two-level", "cg-block-jacobi", "cg-jacobi",
                                   "cg-ic", "reference"}) {
    const BenchMeasurement m = measure_bench_case(p, solver, 1e-6);
    EXPECT_EQ(m.bonds, ref.bonds) << solver;
    EXPECT_LT(bench_relative_error(m.result.C, ref.result.C), 1e-9) << solver;
  }
  // Central differences: O(ε²) ≈ 5e-9 at ε = 1e-4, plus the stopping tolerance.
  const BenchMeasurement dyn = measure_bench_case(p, "dynamic-1e-4", 1e-6);
  EXPECT_GT(dyn.result.diagnostics.iterations, 0);
  EXPECT_LT(bench_relative_error(dyn.result.C, ref.result.C), 1e-6);
}

TEST(Benchmark, SkipsBySizeAndScoresThePapersConstants) {
  EXPECT_TRUE(bench_case_skipped(16, "cholmod-amd", 15, 20));
  EXPECT_FALSE(bench_case_skipped(15, "cholmod-metis", 15, 20));
  EXPECT_FALSE(bench_case_skipped(60, "cg-two-level", 15, 20));
  EXPECT_TRUE(bench_case_skipped(21, "cg-ic", 15, 20));
  EXPECT_TRUE(bench_case_skipped(21, "dynamic-1e-6", 15, 20));
  qrl::Matrix6d ref = qrl::Matrix6d::Identity() * 2.0;
  qrl::Matrix6d C = ref;
  C(3, 3) = 100;  // not one of the paper's constants
  EXPECT_EQ(bench_relative_error(C, ref), 0.0);
  C(5, 5) = 2.5;  // C44
  EXPECT_DOUBLE_EQ(bench_relative_error(C, ref), 0.25);
}

}  // namespace
