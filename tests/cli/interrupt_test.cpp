// An interrupted qrl-stiffness (SIGINT, SIGTERM, SIGHUP) leaves what was there: output files that existed
// keep their content, no temporary file (.out.json.tmp.*) remains, and the exit status is not 0.
// The run is long (N = 14, 50 realizations: minutes), so the signal arrives while it computes;
// an interruption inside a write is tested on the library level (tests/app/atomic_file_test.cpp),
// since the tool writes its files only at the end.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <string>
#include <thread>

#include "cli/tool.hpp"

namespace {

using qrl_cli_test::names_in;
using qrl_cli_test::Process;
using qrl_cli_test::slurp;
using qrl_cli_test::spit;
using qrl_cli_test::TempDir;

const std::string kOldJson = "{\"old\": \"results that must survive\"}\n";
const std::string kOldNetwork = "# an old network file that must survive\n";

class Interrupted : public ::testing::TestWithParam<int> {};

TEST_P(Interrupted, LeavesTheOldFilesAndNoTemporaries) {
  const int signal = GetParam();
  TempDir dir;
  spit(dir / "out.json", kOldJson);
  spit(dir / "net.txt", kOldNetwork);
  Process p({"--cells", "14", "--realizations", "50", "--json", "out.json", "--write-network",
             "net.txt"},
            dir.path().string());
  // The progress line comes after option parsing, validation and the generation of the network
  // to write, right before the ensemble starts.
  ASSERT_TRUE(p.wait_for_stderr("realization(s) of N = 14", std::chrono::seconds(120)))
      << p.stderr_so_far();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  p.send(signal);
  const auto o = p.wait(std::chrono::seconds(60));
  ASSERT_FALSE(o.timed_out) << "did not stop on signal " << signal << "\n" << o.describe();
  EXPECT_FALSE(o.exited && o.exit_code == 0) << o.describe();
  // The tool's handler exits with 128 + the signal (as a shell reports a death by that signal).
  EXPECT_TRUE((o.exited && o.exit_code == 128 + signal) || o.signal == signal) << o.describe();
  EXPECT_EQ(o.err.find("done (50/50)"), std::string::npos) << "finished before the signal";
  EXPECT_EQ(slurp(dir / "out.json"), kOldJson);
  EXPECT_EQ(slurp(dir / "net.txt"), kOldNetwork);
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"out.json", "net.txt"}));
}

// SIGHUP: the terminal closed (the tools install one handler, qrl::internal::
// remove_temporaries_on_signals, for all three).
INSTANTIATE_TEST_SUITE_P(Signals, Interrupted, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(info.param == SIGINT    ? "SIGINT"
                                              : info.param == SIGTERM ? "SIGTERM"
                                                                      : "SIGHUP");
                         });

// Without any output file given, an interrupted run also just stops with a non-zero status.
TEST(Interrupted, WithoutOutputFilesStopsWithNonZeroStatus) {
  TempDir dir;
  Process p({"--cells", "14", "--realizations", "50"}, dir.path().string());
  ASSERT_TRUE(p.wait_for_stderr("realization(s) of N = 14", std::chrono::seconds(120)))
      << p.stderr_so_far();
  p.send(SIGTERM);
  const auto o = p.wait(std::chrono::seconds(60));
  ASSERT_FALSE(o.timed_out) << o.describe();
  EXPECT_FALSE(o.exited && o.exit_code == 0) << o.describe();
  EXPECT_TRUE(names_in(dir.path()).empty());
}

}  // namespace
