// qrl-stiffness and the machine's resources: a run that cannot fit in memory is refused up front
// with its estimate (exit 2); under an address-space limit (ulimit -v) every run ends within
// seconds, and if it fails, with a message about memory (it used to spin forever in OpenBLAS's
// allocator); --threads 1 holds for BLAS and OpenMP too; a binary or enormous network file is
// refused at once, without raw control bytes in the message.
#include <gtest/gtest.h>

#include "address_sanitizer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <string>

#include "cli/tool.hpp"

namespace {

using namespace qrl_cli_test;
using Clock = std::chrono::steady_clock;


// A run under an address-space limit ends within seconds: judged by its CPU time, not its wall
// time. The bug these tests catch spins in an allocator (OpenBLAS retried a failed buffer forever
// at full CPU), which CPU time shows; the other tests of the suite sharing the two cores (ctest
// -j2) only stretch the wall time (the every-method test below, 4 s alone, once took 23 s in the
// fast suite and failed the 10 s wall-time bound it had then). A run that blocks without spinning
// is caught by the 20 s timeout.
constexpr double kMostCpuSeconds = 10.0;

bool mentions_memory(const std::string& text) {
  return text.find("memory") != std::string::npos || text.find("address space") != std::string::npos;
}

bool has_raw_control_bytes(const std::string& text) {
  return std::any_of(text.begin(), text.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return (u < 0x20 && c != '\n') || u == 0x7f;
  });
}

TEST(Resources, RunTooLargeForTheMachineIsRefusedWithTheEstimate) {
  // 64 realizations of N = 200 at once need ~14 TB by any estimate: refused on every machine.
  const Outcome o = run_tool({"--cells", "200", "--realizations", "64", "--threads", "64", "-q"}, "",
                             {}, std::chrono::seconds(20));
  EXPECT_EQ(o.exit_code, 2) << o.describe();
  EXPECT_NE(o.err.find("N = 200"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("needs ~"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("available"), std::string::npos) << o.err;
  EXPECT_TRUE(o.out.empty()) << o.out;
}

// Every address-space limit from what the dynamic loader and the libraries' initialisers need to
// what the run needs: each run ends within seconds, either done or with a non-zero exit and a
// message about memory. The lowest limit is 80 MiB: with MPI linked (issue 17) the tool maps
// ~60 MB before main(), and at 64 MiB libgfortran's initialiser (OpenBLAS's dependency) fails its
// first calloc and recurses in its own error handler until the stack overflows (5 of 30 starts
// measured), before any code of qrl runs; from 80 MiB on, 60 of 60 starts were refused cleanly.
TEST(Resources, UnderAnAddressSpaceLimitEveryRunEndsWithAMessage) {
  if (kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space";
  int refused = 0, done = 0;
  for (rlim_t mb = 80; mb <= 464; mb += 32) {
    Environment env;
    env.address_space_limit = mb << 20;
    const Outcome o = run_tool({"--cells", "4", "--realizations", "2", "-q"}, "", env,
                               std::chrono::seconds(20));
    SCOPED_TRACE("ulimit -v " + std::to_string(mb << 10));
    EXPECT_FALSE(o.timed_out) << o.describe();
    EXPECT_LT(o.cpu_seconds, kMostCpuSeconds) << o.describe();
    ASSERT_TRUE(o.exited) << o.describe();
    if (o.exit_code == 0) {
      ++done;
    } else {
      ++refused;
      EXPECT_TRUE(o.exit_code == 1 || o.exit_code == 2) << o.describe();
      EXPECT_TRUE(mentions_memory(o.err)) << o.describe();
    }
  }
  EXPECT_GT(refused, 0);  // the smallest limits are refused
  EXPECT_GT(done, 0);     // and the largest suffice (~0.3 GB)
}

// Issue 25: the same for every method and solver, which each have their own allocations and BLAS
// callers (Ceres's CHOLMOD, PETSc's multigrid, the fracture's rank-one updates): from the smallest
// limit to one that suffices, every run ends within seconds, done or with exit 1 or 2 and a
// message about memory. The limits step by 64 MiB from 80 MiB (above the dynamic loader's needs,
// see above) to 528 MiB, beyond what each run maps (PETSc's libraries and MPI's start: ~0.5 GB);
// 208 and 400 MiB are where the nonlinear and the PETSc run used to spin in OpenBLAS for ever.
TEST(Resources, UnderAnAddressSpaceLimitEveryMethodEndsWithAMessage) {
  if (kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space";
  const std::string stiffness = tool_path("qrl-stiffness");
  const std::vector<std::pair<std::string, std::vector<std::string>>> runs = {
      {stiffness, {"--cells", "3", "--method", "nonlinear", "-q"}},
      {stiffness, {"--cells", "3", "--method", "dynamic", "-q"}},
      {stiffness, {"--cells", "3", "--realizations", "1", "--solver", "petsc", "-q"}},
      {tool_path("qrl-fracture"), {"--cells", "3", "-q"}},
      {tool_path("qrl-strength"), {"--cells", "3", "--realizations", "1", "--random-directions", "1", "-q"}},
  };
  for (const auto& [program, args] : runs) {
    int done = 0;
    for (rlim_t mb = 80; mb <= 528; mb += 64) {
      Environment env;
      env.address_space_limit = mb << 20;
      const Outcome o = run_tool(args, "", env, std::chrono::seconds(20), program);
      std::string command = program;
      for (const std::string& a : args) command += " " + a;
      SCOPED_TRACE(command + ", ulimit -v " + std::to_string(mb << 10));
      EXPECT_FALSE(o.timed_out) << o.describe();
      EXPECT_LT(o.cpu_seconds, kMostCpuSeconds) << o.describe();
      ASSERT_TRUE(o.exited) << o.describe();
      if (o.exit_code == 0) {
        ++done;
        break;  // a larger limit only adds room
      }
      EXPECT_TRUE(o.exit_code == 1 || o.exit_code == 2) << o.describe();
      EXPECT_TRUE(mentions_memory(o.err)) << o.describe();
    }
    EXPECT_GT(done, 0) << program << ": no limit up to 528 MiB sufficed";
  }
}

// CPU time at most the wall time (one core), with 10 % and 0.1 s for the process's start and
// the machine's timer granularity; a loaded machine only lengthens the wall time.
TEST(Resources, ThreadsOneUsesOneCore) {
  const auto start = Clock::now();
  const Outcome o = run_tool({"--cells", "6", "--realizations", "2", "--threads", "1", "-q"}, "",
                             {}, std::chrono::seconds(120));
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  ASSERT_EQ(o.exit_code, 0) << o.describe();
  EXPECT_LE(o.cpu_seconds, 1.1 * wall + 0.1) << "cpu " << o.cpu_seconds << " s, wall " << wall << " s";
}

TEST(Resources, HugeSparseNetworkFileIsRefusedAtOnce) {
  TempDir dir;
  const std::string path = dir / "sparse.qrl";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, off_t(1) << 30), 0);  // 1 GiB of NUL bytes, no disk blocks
  ::close(fd);
  const auto start = Clock::now();
  const Outcome o = run_tool({"--network", path, "-q"}, "", {}, std::chrono::seconds(20));
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(o.exit_code, 2) << o.describe();
  EXPECT_LT(wall, 2.0);
  EXPECT_NE(o.err.find("sparse.qrl:1:"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("\\x00"), std::string::npos) << o.err;
  EXPECT_FALSE(has_raw_control_bytes(o.err)) << o.err;
}

TEST(Resources, BinaryNetworkFileIsQuotedEscaped) {
  TempDir dir;
  std::string bytes = "# qrl-network v1\nbox 5 5 5\nparticles 2\n";
  for (int c = 0x80; c < 0x100; ++c) bytes.push_back(static_cast<char>(c));  // no controls
  bytes += " 1 2\n";  // x is that token
  spit(dir / "high.qrl", bytes);
  spit(dir / "escape.qrl", "box 5 5 5\n\x1b[2J\x1b[31m 1 2\n");
  for (const std::string name : {"high.qrl", "escape.qrl"}) {
    const Outcome o = run_tool({"--network", dir / name, "-q"}, "", {}, std::chrono::seconds(20));
    EXPECT_EQ(o.exit_code, 2) << o.describe();
    EXPECT_NE(o.err.find(name + ":"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("\\x"), std::string::npos) << o.err;
    EXPECT_FALSE(has_raw_control_bytes(o.err)) << o.err;
    EXPECT_EQ(o.err.find_first_of(std::string(1, '\x80') + "\xff"), std::string::npos) << o.err;
  }
}

TEST(Resources, OverlongLineIsRefusedWithItsNumber) {
  TempDir dir;
  spit(dir / "long.qrl", "# qrl-network v1\n# " + std::string(5000, 'x') + "\nbox 5 5 5\n");
  const Outcome o = run_tool({"--network", dir / "long.qrl", "-q"}, "", {}, std::chrono::seconds(20));
  EXPECT_EQ(o.exit_code, 2) << o.describe();
  EXPECT_NE(o.err.find("long.qrl:2: expected a line of at most 4096 characters"), std::string::npos) << o.err;
  EXPECT_LT(o.err.size(), 400u) << o.err;
}

}  // namespace
