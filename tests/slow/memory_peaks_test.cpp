// The memory estimate (qrl/memory.hpp) against peaks measured now, not read from data/: each case
// runs the built qrl-stiffness in a child process and takes its ru_maxrss (wait4), so a change
// that moves memory use is caught even before data/memory_peaks.csv is remeasured. ~50 s and up to
// 3 GB (N = 60); slow-labelled.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "address_sanitizer.hpp"
#include "qrl/memory.hpp"

namespace {

// The promise: within ±25 % of each peak.
constexpr double kLowest = 0.75, kHighest = 1.25;

struct Case {
  int cells;
  const char* method;
  const char* solver;
  double cphi0;
};

// Peak resident bytes of `qrl-stiffness -q --cells N --realizations 1 --threads 1 ...`; -1 when it failed.
double measured_peak(const Case& c) {
  const std::string tool = std::string(QRL_BINARY_DIR) + "/qrl-stiffness";
  std::vector<std::string> args = {tool, "-q", "--cells", std::to_string(c.cells), "--realizations", "1",
                                   "--threads", "1", "--method", c.method};
  if (std::string(c.method) == "static") args.insert(args.end(), {"--solver", c.solver});
  if (c.cphi0 != 0) args.insert(args.end(), {"--cphi0", std::to_string(c.cphi0)});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);  // else the child's freopen would write this process's buffer a second time
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (!::freopen("/dev/null", "w", stdout)) ::_exit(126);
    ::execv(tool.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  if (::wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  return 1024.0 * static_cast<double>(usage.ru_maxrss);  // Linux: kilobytes
}

TEST(MemoryPeaks, EstimatesAreWithinAQuarterOfPeaksMeasuredNow) {
  if (kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer's shadow memory and quarantine are not the tools'";
  const Case cases[] = {{4, "static", "cholmod", 0}, {10, "static", "cholmod", 0}, {8, "static", "auto", -0.11},
                        {20, "static", "cg", 0},     {40, "static", "cg", 0},      {60, "static", "cg", 0},
                        {20, "static", "cg", 1},     {8, "dynamic", "auto", 0},    {4, "nonlinear", "auto", 0}};
  for (const auto& c : cases) {
    qrl::QrlParameters p;
    p.cells = c.cells;
    p.c_phi0 = c.cphi0;
    qrl::MemoryOptions o;
    ASSERT_TRUE(qrl::from_string(c.method, &o.method));
    ASSERT_TRUE(qrl::from_string(c.solver, &o.solver.solver)) << c.solver;  // the names --solver takes
    const double estimate = qrl::estimate_memory(p, o).resident_bytes;
    const double peak = measured_peak(c);
    char what_text[96];
    std::snprintf(what_text, sizeof what_text, "N = %d, %s, %s, cphi0 %g", c.cells, c.method, c.solver, c.cphi0);
    const std::string what = what_text;
    ASSERT_GT(peak, 0) << what << ": qrl-stiffness failed";
    std::printf("%s: estimate %.1f MB, peak %.1f MB, ratio %.3f\n", what.c_str(), estimate / 1e6, peak / 1e6,
                estimate / peak);
    EXPECT_GE(estimate, kLowest * peak) << what;
    EXPECT_LE(estimate, kHighest * peak) << what;
  }
}

}  // namespace
