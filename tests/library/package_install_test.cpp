// The installed package, used as a user would: `cmake --install` of this build (component
// Development) into a fresh prefix, then the consumer project tests/package configured with
// find_package(qrl CONFIG REQUIRED) against that prefix alone, built and run; and the same
// consumer compiled with `pkg-config --cflags --libs qrl`. The consumer solves a network of its own
// (a perturbed simple cubic lattice, tests/package/perturbed_cubic.hpp); its printed C must equal
// what this process computes for the same network, and the unperturbed lattice must give the exact
// Born values. Takes ~10 s (one small compile per test), so it stays in the fast set.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "package/perturbed_cubic.hpp"
#include "qrl/stiffness.hpp"

namespace {

// NAME:TYPE=VALUE entries of this build's CMakeCache.txt.
std::map<std::string, std::string> cmake_cache() {
  std::map<std::string, std::string> cache;
  std::ifstream in(std::string(QRL_BINARY_DIR) + "/CMakeCache.txt");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == '/') continue;
    const auto colon = line.find(':'), equals = line.find('=');
    if (colon == std::string::npos || equals == std::string::npos || colon > equals) continue;
    cache[line.substr(0, colon)] = line.substr(equals + 1);
  }
  return cache;
}

std::string shell_quoted(const std::string& s) { return "'" + s + "'"; }

// Runs a shell command, its output going to `log`; returns its exit status.
int run(const std::string& command, const std::string& log) {
  return std::system((command + " > " + shell_quoted(log) + " 2>&1").c_str());
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The 6×6 matrix printed after "C =" by the consumer.
qrl::Matrix6d parse_consumer_C(const std::string& output) {
  qrl::Matrix6d C = qrl::Matrix6d::Constant(std::nan(""));
  const auto at = output.find("C =\n");
  if (at == std::string::npos) return C;
  std::istringstream in(output.substr(at + 4));
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) in >> C(i, j);
  return C;
}

class PackageInstall : public ::testing::Test {
 protected:
  void SetUp() override {
    cache_ = cmake_cache();
    cmake_ = cache_.count("CMAKE_COMMAND") ? cache_["CMAKE_COMMAND"] : "cmake";
    cxx_ = cache_.count("CMAKE_CXX_COMPILER") ? cache_["CMAKE_CXX_COMPILER"] : "c++";
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::string(QRL_BINARY_DIR) + "/package_install_test/" + info->name() + "-" +
           std::to_string(::getpid());
    prefix_ = dir_ + "/prefix";
    ASSERT_EQ(std::system(("rm -rf " + shell_quoted(dir_) + " && mkdir -p " + shell_quoted(dir_)).c_str()), 0);
    const std::string log = dir_ + "/install.log";
    ASSERT_EQ(run(shell_quoted(cmake_) + " --install " + shell_quoted(QRL_BINARY_DIR) + " --prefix " +
                      shell_quoted(prefix_) + " --component Development",
                  log),
              0)
        << slurp(log);
    for (const char* file : {"/include/qrl/network.hpp", "/include/qrl/stiffness.hpp",
                             "/include/qrl/export.hpp", "/include/qrl/qrl.hpp",
                             "/lib/cmake/qrl/qrlConfig.cmake", "/lib/cmake/qrl/qrlConfigVersion.cmake",
                             "/lib/cmake/qrl/qrlTargets.cmake", "/lib/pkgconfig/qrl.pc",
                             "/lib/libqrl_stiffness.a"})
      ASSERT_TRUE(std::ifstream(prefix_ + file).good()) << prefix_ + file << " not installed";
    // The tools' application layer (src/app, with CLI11) is not part of the library.
    ASSERT_FALSE(std::ifstream(prefix_ + "/lib/libqrl_app.a").good()) << "libqrl_app.a installed";
  }
  void TearDown() override {
    // Kept after a failure, for inspection; the parent goes once empty.
    if (!HasFailure())
      std::system(("rm -rf " + shell_quoted(dir_) + "; rmdir " +
                   shell_quoted(std::string(QRL_BINARY_DIR) + "/package_install_test") + " 2>/dev/null")
                      .c_str());
  }

  // Runs the consumer with the arguments; checks its exit status and returns its output.
  std::string consume(const std::string& executable, const std::string& arguments) {
    const std::string log = dir_ + "/run.log";
    EXPECT_EQ(run(shell_quoted(executable) + " " + arguments, log), 0) << slurp(log);
    return slurp(log);
  }

  // The consumer's C for (perturbation, n) must be this process's C for the same network.
  void expect_same_stiffness(const std::string& executable, double perturbation, int n) {
    const std::string output = consume(executable, std::to_string(perturbation) + " " + std::to_string(n));
    const qrl::Matrix6d C = parse_consumer_C(output);
    consumer::CubicParameters p;
    p.perturbation = perturbation;
    p.n = n;
    qrl::StaticOptions options;
    options.solver = qrl::LinearSolver::cholmod;
    const qrl::Matrix6d expected = qrl::static_stiffness(consumer::perturbed_cubic(p), options).C;
    // Same code and the same network: equal up to differences in compilation (FMA contraction,
    // flags), far below the 1e-10 allowed here.
    EXPECT_LE((C - expected).cwiseAbs().maxCoeff(), 1e-10 * expected.cwiseAbs().maxCoeff())
        << output << "\nexpected\n" << expected;
  }

  std::map<std::string, std::string> cache_;
  std::string cmake_, cxx_, dir_, prefix_;
};

TEST_F(PackageInstall, CMakeConsumerFindsBuildsAndRuns) {
  const std::string build = dir_ + "/build";
  const std::string log = dir_ + "/consumer.log";
  const std::string configure = shell_quoted(cmake_) + " -S " + shell_quoted(std::string(QRL_SOURCE_DIR) + "/tests/package") +
                          " -B " + shell_quoted(build) + " -DCMAKE_PREFIX_PATH=" + shell_quoted(prefix_) +
                          " -DCMAKE_CXX_COMPILER=" + shell_quoted(cxx_) + " -DCMAKE_BUILD_TYPE=Release" +
                          // The library needs neither: only the tools parse options and write JSON.
                          " -DCMAKE_DISABLE_FIND_PACKAGE_CLI11=ON -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON";
  ASSERT_EQ(run(configure, log), 0) << slurp(log);
  // It found the installed package, not this build tree.
  const std::string consumer_cache = slurp(build + "/CMakeCache.txt");
  EXPECT_NE(consumer_cache.find("qrl_DIR:PATH=" + prefix_ + "/lib/cmake/qrl"), std::string::npos);
  ASSERT_EQ(run(shell_quoted(cmake_) + " --build " + shell_quoted(build), log), 0) << slurp(log);

  const std::string executable = build + "/qrl-package-consumer";
  const std::string exact = consume(executable, "0 3");
  EXPECT_NE(exact.find("exact Born values"), std::string::npos) << exact;
  expect_same_stiffness(executable, 0.05, 4);
}

TEST_F(PackageInstall, PkgConfigConsumerCompilesAndRuns) {
  if (std::system("pkg-config --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no pkg-config";
  const std::string log = dir_ + "/pkgconfig.log";
  const std::string flags = "PKG_CONFIG_PATH=" + shell_quoted(prefix_ + "/lib/pkgconfig") + " pkg-config";
  ASSERT_EQ(run(flags + " --exists --print-errors qrl", log), 0) << slurp(log);
  const std::string executable = dir_ + "/pkgconfig-consumer";
  const std::string compile = shell_quoted(cxx_) + " -std=c++17 -O2 -I" +
                              shell_quoted(std::string(QRL_SOURCE_DIR) + "/tests/package") + " " +
                              shell_quoted(std::string(QRL_SOURCE_DIR) + "/tests/package/main.cpp") + " -o " +
                              shell_quoted(executable) + " $(" + flags + " --cflags --libs qrl)";
  ASSERT_EQ(run(compile, log), 0) << compile << "\n" << slurp(log);
  const std::string exact = consume(executable, "0 3");
  EXPECT_NE(exact.find("exact Born values"), std::string::npos) << exact;
  expect_same_stiffness(executable, 0.05, 4);
}

}  // namespace
