// qrl-convergence's CSV (app/convergence_table.hpp) reads back what it wrote: texts with commas
// and quotes survive, NaN stays NaN, and the reference row is found by its setting.
#include "app/convergence_table.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "qrl/error.hpp"

namespace {

using qrl::internal::ConvergenceRow;

TEST(ConvergenceTable, CsvReadsBackWhatItWrote) {
  qrl::internal::ConvergenceStudy study;
  study.options.preconditioners = {qrl::CgPreconditioner::two_level};
  ConvergenceRow ref;
  ref.method = "static-cholmod";
  ref.setting = "reference";
  ref.wall = 0.25;
  ref.cpu = 0.5;
  ref.C = {7.5, 2.5, 2.25};
  ref.is_reference = true;
  ref.detail = "residual 1e-16; rcond 0.3, factor nnz 10";
  qrl::internal::compare_with_reference(ref, ref.C);
  ConvergenceRow failed;
  failed.method = "dynamic-onesided-eps1e-06";
  failed.setting = "incomplete";
  failed.detail = "failed: \"max_steps\", reached";
  study.rows = {ref, failed};
  const std::string path = testing::TempDir() + "convergence_table_test_" + std::to_string(getpid()) + ".csv";
  {
    std::ofstream out(path);
    qrl::internal::write_convergence_csv(out, study, "two-level", "summary line\n");
  }
  const auto table = qrl::internal::read_convergence_csv(path);
  std::remove(path.c_str());
  EXPECT_EQ(table.title, qrl::internal::convergence_title(study));
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_TRUE(table.rows[0].is_reference);
  EXPECT_EQ(table.rows[0].max_err, 0.0);
  EXPECT_EQ(table.rows[0].C.C44, 2.25);
  EXPECT_EQ(table.rows[0].detail, ref.detail);
  EXPECT_FALSE(table.rows[1].is_reference);
  EXPECT_TRUE(std::isnan(table.rows[1].wall));
  EXPECT_EQ(table.rows[1].detail, failed.detail);
}

TEST(ConvergenceTable, AMissingFileIsRefusedByName) {
  EXPECT_THROW(qrl::internal::read_convergence_csv("/nonexistent/convergence.csv"), qrl::InvalidInput);
}

}  // namespace
