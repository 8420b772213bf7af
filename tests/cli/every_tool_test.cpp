// What qrl-stiffness does with bad input and signals, every tool does (issue 11 §5): qrl-bench and
// qrl-bench-lattice parse strictly (exit 2, the option and its range named), an interrupted
// qrl-bench takes its worker with it, qrl-sweep exits 3 when no value gives a stable lattice,
// homogenization-example knows --help, and a default --lmin above --acut is either irrelevant
// (no angle springs: it follows acut) or refused as the default it is.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/tool.hpp"

namespace {

namespace fs = std::filesystem;
using qrl_cli_test::Outcome;
using qrl_cli_test::Process;
using qrl_cli_test::run_tool;
using qrl_cli_test::TempDir;

const std::string kBench = QRL_BINARY_DIR "/qrl-bench";
const std::string kBenchLattice = QRL_BINARY_DIR "/qrl-bench-lattice";
const std::string kSweep = QRL_BINARY_DIR "/qrl-sweep";
const std::string kStiffness = QRL_BINARY_DIR "/qrl-stiffness";
const std::string kExample = QRL_BINARY_DIR "/examples/homogenization-example";

Outcome run(const std::string& program, const std::vector<std::string>& args) {
  TempDir dir;
  return run_tool(args, dir.path().string(), {}, std::chrono::seconds(60), program);
}

void expect_refused(const std::string& program, const std::vector<std::string>& args,
                    const std::string& message) {
  const auto o = run(program, args);
  EXPECT_TRUE(o.exited && o.exit_code == 2) << o.describe();
  EXPECT_NE(o.err.find(message), std::string::npos) << message << "\n" << o.describe();
  EXPECT_EQ(o.out, "") << "ran after refusing";
}

TEST(EveryTool, BenchParsesStrictly) {
  const std::string cells = "allowed is comma-separated integer 1..200 with N*sqrt(2) >= 2*acut";
  expect_refused(kBench, {"--cells", "x"}, "--cells = 'x' is not an integer: " + cells);
  expect_refused(kBench, {"--cells", "0"}, "--cells = '0' is out of range: " + cells);
  expect_refused(kBench, {"--cells", "5,"}, "--cells = '' is empty");
  expect_refused(kBench, {"--cells", "2"}, "--cells = '2': cells = 2 is out of range");
  expect_refused(kBench, {"--solvers", "bogus"}, "--solvers = 'bogus' is not a solver: allowed is");
  expect_refused(kBench, {"--solvers", "dynamic-0"}, "--solvers = 'dynamic-0' is out of range");
  expect_refused(kBench, {"--solvers", "dynamic-x"}, "--solvers = 'x' is not a number");
  expect_refused(kBench, {"--kdev", "nan"}, "--kdev = 'nan' is not a finite number: allowed is 0 <= kdev < 1");
  expect_refused(kBench, {"--cg-tol", "1"}, "--cg-tol = '1' is out of range: allowed is 0 < cg-tol < 1");
  expect_refused(kBench, {"--max-cholmod-cells", "1.5"}, "--max-cholmod-cells = '1.5' is not an integer");
  expect_refused(kBench, {"--angles", "maybe"}, "--angles");
  expect_refused(kBenchLattice, {"--cells", "x"}, "--cells = 'x' is not an integer");
  expect_refused(kBenchLattice, {"--repeats", "0"}, "--repeats = '0' is out of range: allowed is integer 1..1000000");
}

// The pids of the processes whose parent is `parent`.
std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "stat");
    std::string stat;
    std::getline(in, stat);
    // pid (comm) state ppid ...; comm may hold spaces, so read after the last ')'.
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    char state = 0;
    long ppid = 0;
    if (std::sscanf(stat.c_str() + close + 1, " %c %ld", &state, &ppid) == 2 && ppid == parent)
      out.push_back(static_cast<pid_t>(std::atol(name.c_str())));
  }
  return out;
}

class BenchInterrupted : public ::testing::TestWithParam<int> {};

TEST_P(BenchInterrupted, TakesItsWorkerWithIt) {
  const int signal = GetParam();
  TempDir dir;
  // One case that runs for about a minute (dynamic relaxation to an unreachable tolerance).
  Process p({"--cells", "6", "--solvers", "dynamic-1e-15", "--angles", "no"}, dir.path().string(),
            {}, kBench);
  std::vector<pid_t> workers;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (workers.empty() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    workers = children_of(p.pid());
  }
  ASSERT_EQ(workers.size(), 1u) << "no worker process appeared";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  p.send(signal);
  const auto o = p.wait(std::chrono::seconds(30));
  EXPECT_TRUE(o.exited && o.exit_code == 128 + signal) << o.describe();
  const auto gone = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (::kill(workers[0], 0) == 0 && std::chrono::steady_clock::now() < gone)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const bool alive = ::kill(workers[0], 0) == 0;
  if (alive) ::kill(workers[0], SIGKILL);
  EXPECT_FALSE(alive) << "the worker outlived qrl-bench";
}

INSTANTIATE_TEST_SUITE_P(Signals, BenchInterrupted, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(info.param == SIGINT    ? "SIGINT"
                                              : info.param == SIGTERM ? "SIGTERM"
                                                                      : "SIGHUP");
                         });

// Every value unstable (a_cut = 0.5 d: no bonds at all): the CSV records it, the exit code says it.
TEST(EveryTool, SweepWithoutAStablePointExits3) {
  TempDir dir;
  const auto o = run_tool({"--param", "acut", "--values", "0.5", "--cells", "2", "--realizations",
                           "1", "--csv", "out.csv", "--quiet"},
                          dir.path().string(), {}, std::chrono::seconds(60), kSweep);
  EXPECT_TRUE(o.exited && o.exit_code == 3) << o.describe();
  EXPECT_NE(o.err.find("qrl-sweep: unstable lattice: no value of the sweep gives a stable lattice"),
            std::string::npos)
      << o.describe();
  EXPECT_NE(qrl_cli_test::slurp(dir / "out.csv").find(",unstable,"), std::string::npos);
}

TEST(EveryTool, ExampleKnowsHelpAndRefusesUnknownOptions) {
  if (!fs::exists(kExample)) GTEST_SKIP() << "homogenization-example is not built (QRL_BUILD_EXAMPLES)";
  for (const char* help : {"--help", "-h"}) {
    const auto o = run(kExample, {help});
    EXPECT_TRUE(o.exited && o.exit_code == 0) << o.describe();
    EXPECT_EQ(o.out.rfind("usage: homogenization-example [NETWORK_FILE]", 0), 0u) << o.describe();
  }
  const auto bogus = run(kExample, {"--bogus"});
  EXPECT_TRUE(bogus.exited && bogus.exit_code == 2) << bogus.describe();
  EXPECT_NE(bogus.err.find("unknown option '--bogus'"), std::string::npos) << bogus.describe();
  const auto two = run(kExample, {"a.qrl", "b.qrl"});
  EXPECT_TRUE(two.exited && two.exit_code == 2) << two.describe();
  EXPECT_NE(two.err.find("more than one network file"), std::string::npos) << two.describe();
  // After "--" a name is a file name, even one that starts with '-'.
  const auto dashed = run(kExample, {"--", "--help"});
  EXPECT_TRUE(dashed.exited && dashed.exit_code == 2) << dashed.describe();
  EXPECT_NE(dashed.err.find("cannot open network file '--help'"), std::string::npos) << dashed.describe();
}

// Without angle springs L_min does nothing, so its default follows a smaller --acut; with them
// the refusal says the value was the default.
TEST(EveryTool, DefaultLminFollowsAcutOnlyWithoutAngleSprings) {
  const auto plain = run(kStiffness, {"--cells", "3", "--acut", "1.2", "--realizations", "1", "--quiet"});
  EXPECT_TRUE(plain.exited && plain.exit_code == 0) << plain.describe();
  expect_refused(kStiffness, {"--cells", "3", "--acut", "1.2", "--cphi0", "1", "--quiet"},
                 "--lmin defaults to 1.7 (d), above --acut = 1.2 with angle springs (c_phi0 != 0): "
                 "give --lmin <= 1.2");
  // Given by the user, it is the user's value that is refused.
  expect_refused(kStiffness, {"--cells", "3", "--acut", "1.2", "--lmin", "1.7", "--quiet"},
                 "lmin = 1.7 is out of range: allowed is 0 <= L_min <= a_cut = 1.2");
  expect_refused(kSweep, {"--param", "cphi0", "--values", "0,1", "--acut", "1.2", "--cells", "3", "--quiet"},
                 "--lmin defaults to 1.7 (d), above --acut = 1.2");
}

// Issue 25: a tiny k_dev is a valid input. Below ~1e-162 the displacement sampler's sphere test
// compared two underflowed zeros and never returned; a subnormal one was "not a finite number".
TEST(EveryTool, TinyKdevRuns) {
  for (const char* kdev : {"1e-200", "4.9e-324"}) {
    const auto o = run(kStiffness, {"--cells", "3", "--kdev", kdev, "--realizations", "1", "--quiet"});
    EXPECT_TRUE(o.exited && o.exit_code == 0) << kdev << "\n" << o.describe();
  }
}

}  // namespace
