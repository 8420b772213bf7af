// qrl-convergence's CSV (app/convergence_table.hpp) reads back what it wrote: texts with commas
// and quotes survive, NaN stays NaN, and the reference row is found by its setting.
#include "qrl_convergence/convergence_table.hpp"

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

// Text of the file is never shown raw (issue 25, item 11): a line with ESC and BEL bytes is quoted
// escaped (and shortened) in the refusal, and the texts kept for the plot are escaped.
TEST(ConvergenceTable, FileTextIsEscaped) {
  const std::string path = testing::TempDir() + "convergence_table_escape_" + std::to_string(getpid()) + ".csv";
  const std::string header = "# qrl-convergence: N = 3\x1b[2J\n"
                             "method,setting,wall_time_s,rel_err_C11,rel_err_C12,rel_err_C44,max_rel_err,"
                             "cpu_time_s,C11,C12,C44,reference,detail\n";
  const std::string row = "static-cg-\x1b]0;x\x07,reference,0.1,0,0,0,0,0.1,1,1,1,cg,done\x07\n";
  auto read = [&](const std::string& text) {
    {
      std::ofstream out(path, std::ios::binary);
      out << text;
    }
    return qrl::internal::read_convergence_csv(path);
  };
  const auto table = read(header + row);
  EXPECT_EQ(table.title, "N = 3\\x1b[2J");
  ASSERT_EQ(table.rows.size(), 1u);
  EXPECT_EQ(table.rows[0].method, "static-cg-\\x1b]0;x\\x07");
  EXPECT_EQ(table.rows[0].detail, "done\\x07");
  std::string message;
  try {
    read(header + "\x1b[31mred\x07,1,2\n");
  } catch (const qrl::InvalidInput& e) {
    message = e.what();
  }
  std::remove(path.c_str());
  EXPECT_EQ(message, "--from-csv " + path + " line 3: expected 13 fields, not 3: '\\x1b[31mred\\x07,1,2'");
}

// A number field is read whole, never as its prefix (strtod read "0.5s" as 0.5 and "fast" as 0: a
// point drawn where no measurement put it).
TEST(ConvergenceTable, ANumberFieldIsANumberOrNan) {
  const std::string path = testing::TempDir() + "convergence_table_number_" + std::to_string(getpid()) + ".csv";
  const std::string header = "# qrl-convergence: N = 3\n"
                             "method,setting,wall_time_s,rel_err_C11,rel_err_C12,rel_err_C44,max_rel_err,"
                             "cpu_time_s,C11,C12,C44,reference,detail\n";
  auto refusal = [&](const std::string& row) {
    {
      std::ofstream out(path, std::ios::binary);
      out << header << row << "\n";
    }
    try {
      qrl::internal::read_convergence_csv(path);
    } catch (const qrl::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no refusal");
  };
  EXPECT_EQ(refusal("static-cholmod,reference,nan,0,0,0,0,0.1,1,1,1,cholmod,"), "no refusal");
  EXPECT_EQ(refusal("static-cholmod,reference,0.5s,0,0,0,0,0.1,1,1,1,cholmod,"),
            "--from-csv " + path + " line 3: wall_time_s = '0.5s' is not a number (or nan)");
  EXPECT_EQ(refusal("static-cholmod,reference,0.5,0,0,0,0,0.1,1,fast,1,cholmod,"),
            "--from-csv " + path + " line 3: C12 = 'fast' is not a number (or nan)");
  EXPECT_EQ(refusal("static-cholmod,reference,0.5,0,0,0,,0.1,1,1,1,cholmod,"),
            "--from-csv " + path + " line 3: max_rel_err = '' is not a number (or nan)");
  std::remove(path.c_str());
}

TEST(ConvergenceTable, AMissingFileIsRefusedByName) {
  EXPECT_THROW(qrl::internal::read_convergence_csv("/nonexistent/convergence.csv"), qrl::InvalidInput);
}

}  // namespace
