// Text of a file is never sent raw to the terminal (issue 25, item 11): ESC and BEL bytes in a CSV
// read back by qrl-convergence --from-csv and qrl-sweep --replot come out as \x1b and \x07, in a
// refusal as in the table printed, as the network reader shows them.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli/tool.hpp"

namespace {

namespace fs = std::filesystem;
using qrl_cli_test::run_tool;
using qrl_cli_test::spit;
using qrl_cli_test::TempDir;
using qrl_cli_test::tool_path;

bool raw_controls(const std::string& text) { return text.find_first_of("\x1b\x07") != std::string::npos; }

TEST(FileText, ConvergenceFromCsvQuotesTheLineEscaped) {
  TempDir dir;
  spit(dir / "in.csv",
       "# qrl-convergence: N = 3\n"
       "method,setting,wall_time_s,rel_err_C11,rel_err_C12,rel_err_C44,max_rel_err,cpu_time_s,C11,C12,C44,"
       "reference,detail\n"
       "\x1b]0;pwned\x07\x1b[2J,1\n");
  const auto o = run_tool({"--from-csv", "in.csv", "--png", "out.png"}, dir.path().string(), {},
                          std::chrono::seconds(60), tool_path("qrl-convergence"));
  EXPECT_TRUE(o.exited && o.exit_code == 2) << o.describe();
  EXPECT_FALSE(raw_controls(o.out + o.err)) << o.describe();
  EXPECT_NE(o.err.find("line 3: expected 13 fields, not 2: '\\x1b]0;pwned\\x07\\x1b[2J,1'"), std::string::npos)
      << o.describe();
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

TEST(FileText, SweepReplotPrintsTheTextsEscaped) {
  std::ifstream in(QRL_SOURCE_DIR "/data/fig3_eta_vs_kdev.csv");
  std::string header, row;
  ASSERT_TRUE(std::getline(in, header) && std::getline(in, row));
  const std::string solver = ",none,construction,";
  const size_t at = row.find(solver);
  ASSERT_NE(at, std::string::npos);
  TempDir dir;
  spit(dir / "in.csv", header + "\n" + row.replace(at, solver.size(), ",none\x1b[2J,construction\x07,") + "\n");
  const auto o = run_tool({"--replot", "in.csv", "--quiet"}, dir.path().string(), {}, std::chrono::seconds(60),
                          tool_path("qrl-sweep"));
  EXPECT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  EXPECT_FALSE(raw_controls(o.out + o.err)) << o.describe();
  EXPECT_NE(o.out.find("none\\x1b[2J, construction\\x07"), std::string::npos) << o.describe();
}

}  // namespace
