// Bit-identical results on any thread count (issue 8): the same qrl-stiffness command gives the
// same JSON, timings aside, and the same --write-network file with --threads 1 and 2, with
// OMP_NUM_THREADS=1 and 2 (and OPENBLAS_NUM_THREADS), and when run again. One test per path
// through the program: generation, static with CHOLMOD and with CG, and the cross-checks
// (--method dynamic, nonlinear). A new path is one more entry in kPaths.
//
// What is stripped before comparing: every key "timings_s", every key ending in "_seconds" or
// "_s" (wall-clock times), at any depth, and parameters.threads if a future version reports it.
// Everything else, every double included, must be equal as text (nlohmann::json prints doubles
// with round-trip precision, so equal text is equal bits).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/tool.hpp"

namespace {

using qrl_cli_test::Environment;
using qrl_cli_test::run_tool;
using qrl_cli_test::slurp;
using qrl_cli_test::TempDir;

bool is_timing(const std::string& key) {
  auto ends_with = [&](const std::string& suffix) {
    return key.size() >= suffix.size() &&
           key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return key == "timings_s" || ends_with("_seconds") || ends_with("_s");
}

void strip_timings(nlohmann::json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      if (is_timing(it.key())) {
        it = j.erase(it);
      } else {
        strip_timings(it.value());
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& e : j) strip_timings(e);
  }
}

struct Outputs {
  std::string json;     // stripped of timings, dumped
  std::string network;  // the --write-network file, byte for byte
};

struct Variant {
  std::string name;
  std::vector<std::string> args;  // added to the path's arguments
  Environment env;
};

// Threads given on the command line, through OpenMP's and OpenBLAS's variables, repeats, and
// memory without huge pages. OMP_NUM_THREADS / OPENBLAS_NUM_THREADS / GLIBC_TUNABLES are removed
// where not set, so the environment of the
// test runner does not decide what is compared.
std::vector<Variant> variants() {
  const Environment plain{{}, {"OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "GLIBC_TUNABLES"}};
  const Environment omp1{{{"OMP_NUM_THREADS", "1"}}, {"OPENBLAS_NUM_THREADS"}};
  const Environment omp2{{{"OMP_NUM_THREADS", "2"}}, {"OPENBLAS_NUM_THREADS"}};
  const Environment blas1{{{"OMP_NUM_THREADS", "1"}, {"OPENBLAS_NUM_THREADS", "1"}}, {}};
  const Environment blas2{{{"OMP_NUM_THREADS", "2"}, {"OPENBLAS_NUM_THREADS", "2"}}, {}};
  // The user's own malloc tunables are kept (no huge pages: app/process_startup.hpp).
  const Environment small_pages{{{"GLIBC_TUNABLES", "glibc.malloc.hugetlb=0"}}, {"OMP_NUM_THREADS"}};
  return {{"--threads 1", {"--threads", "1"}, plain},
          {"--threads 2", {"--threads", "2"}, plain},
          {"--threads 1 again", {"--threads", "1"}, plain},
          {"--threads 2 again", {"--threads", "2"}, plain},
          {"OMP_NUM_THREADS=1", {}, omp1},
          {"OMP_NUM_THREADS=2", {}, omp2},
          {"OMP_NUM_THREADS=2 --threads 1", {"--threads", "1"}, omp2},
          {"OPENBLAS_NUM_THREADS=1", {}, blas1},
          {"OPENBLAS_NUM_THREADS=2", {}, blas2},
          {"GLIBC_TUNABLES=glibc.malloc.hugetlb=0", {}, small_pages}};
}

Outputs run(const std::vector<std::string>& path_args, const Variant& v) {
  TempDir dir;
  std::vector<std::string> args = path_args;
  args.insert(args.end(), v.args.begin(), v.args.end());
  for (const char* a : {"--json", "out.json", "--write-network", "net.txt", "--quiet"}) args.push_back(a);
  const auto o = run_tool(args, dir.path().string(), v.env);
  EXPECT_TRUE(o.exited && o.exit_code == 0) << v.name << ": " << o.describe();
  Outputs r;
  nlohmann::json j = nlohmann::json::parse(slurp(dir / "out.json"), nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << v.name << ": out.json is not JSON";
  strip_timings(j);
  if (j.contains("parameters") && j["parameters"].is_object()) j["parameters"].erase("threads");
  r.json = j.dump(1);
  r.network = slurp(dir / "net.txt");
  return r;
}

// The first line where two texts differ, for the failure message.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream x(a), y(b);
  std::string la, lb;
  for (int n = 1;; ++n) {
    const bool ga = static_cast<bool>(std::getline(x, la)), gb = static_cast<bool>(std::getline(y, lb));
    if (!ga && !gb) return "(equal)";
    if (!ga || !gb || la != lb) return "line " + std::to_string(n) + ": '" + la + "' vs '" + lb + "'";
  }
}

struct Path {
  const char* name;
  std::vector<std::string> args;
  // The slow cross-checks: --threads 1, 2, 1 again, OMP_NUM_THREADS=1, 2 only (the
  // OPENBLAS_NUM_THREADS variants matter for CHOLMOD, which they do not use).
  bool fewer_variants = false;
};
std::ostream& operator<<(std::ostream& os, const Path& p) { return os << p.name; }

class SameResults : public ::testing::TestWithParam<Path> {};

TEST_P(SameResults, OnAnyThreadCountAndRepeated) {
  auto all = variants();
  if (GetParam().fewer_variants) all = {all[0], all[1], all[2], all[4], all[5]};
  const Outputs reference = run(GetParam().args, all.front());
  ASSERT_NE(reference.network.find("bonds"), std::string::npos);
  ASSERT_NE(reference.json.find("\"stiffness_mean\""), std::string::npos) << reference.json;
  EXPECT_EQ(reference.json.find("_seconds"), std::string::npos) << "timings not stripped";
  for (std::size_t k = 1; k < all.size(); ++k) {
    const Outputs r = run(GetParam().args, all[k]);
    EXPECT_TRUE(r.json == reference.json)
        << all[k].name << " vs " << all.front().name << ": JSON differs at "
        << first_difference(reference.json, r.json);
    EXPECT_TRUE(r.network == reference.network)
        << all[k].name << " vs " << all.front().name << ": --write-network differs at "
        << first_difference(reference.network, r.network);
  }
}

// Three realizations, so that --threads 2 runs two workers; angle springs on (cphi0), so that
// every spring kind is generated and solved.
const std::vector<std::string> kLattice = {"--cells", "4", "--realizations", "3", "--kdev", "0.5",
                                           "--cphi0", "0.1", "--seed", "7"};
std::vector<std::string> with(std::vector<std::string> extra,
                              const std::vector<std::string>& base = kLattice) {
  std::vector<std::string> args = base;
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

INSTANTIATE_TEST_SUITE_P(
    Paths, SameResults,
    ::testing::Values(
        // Generation and the static solve, with each linear solver.
        Path{"StaticCholmod", with({"--solver", "cholmod"})},
        Path{"StaticCg", with({"--solver", "cg", "--cg-tol", "1e-8"})},
        Path{"StaticCubicComponents", with({"--solver", "cg", "--components", "cubic"})},
        // The cross-checks (one realization after the other in the tool), kept small: one
        // realization of N = 3, about a second each in Release.
        Path{"Dynamic",
             with({"--method", "dynamic", "--tol", "1e-3", "--load-cases", "paper"},
                  {"--cells", "3", "--realizations", "1", "--kdev", "0.5", "--seed", "7"}),
             true},
        Path{"Nonlinear",
             with({"--method", "nonlinear"},
                  {"--cells", "3", "--realizations", "1", "--kdev", "0.5", "--seed", "7"}),
             true}),
    [](const ::testing::TestParamInfo<Path>& info) { return std::string(info.param.name); });

// Above 8192 particles the sparse products of CG run in OpenMP threads (linalg/block_sparse.cpp):
// N = 13 (8788 particles), one realization, with one and two OpenMP threads.
TEST(SameResults, WithThreadedSparseProducts) {
  const std::vector<std::string> args = {"--cells", "13", "--realizations", "1", "--kdev", "0.6",
                                         "--solver", "cg", "--components", "cubic"};
  const Environment omp1{{{"OMP_NUM_THREADS", "1"}}, {"OPENBLAS_NUM_THREADS"}};
  const Environment omp2{{{"OMP_NUM_THREADS", "2"}}, {"OPENBLAS_NUM_THREADS"}};
  const Outputs reference = run(args, {"OMP_NUM_THREADS=1", {}, omp1});
  for (const Variant& v : {Variant{"OMP_NUM_THREADS=2", {}, omp2},
                           Variant{"OMP_NUM_THREADS=2 --threads 2", {"--threads", "2"}, omp2}}) {
    const Outputs r = run(args, v);
    EXPECT_TRUE(r.json == reference.json) << v.name << ": " << first_difference(reference.json, r.json);
    EXPECT_TRUE(r.network == reference.network) << v.name;
  }
}

// A network read from a file goes the same way: no generation, one realization.
TEST(SameResults, ForANetworkReadFromAFile) {
  TempDir dir;
  {
    const auto o = run_tool({"--cells", "4", "--realizations", "1", "--kdev", "0.4", "--write-network",
                             "in.qrl", "--quiet"},
                            dir.path().string());
    ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  }
  const auto all = variants();
  const Outputs reference = run({"--network", dir / "in.qrl"}, all.front());
  EXPECT_EQ(reference.network, slurp(dir / "in.qrl")) << "read and written back differently";
  for (std::size_t k = 1; k < all.size(); ++k) {
    const Outputs r = run({"--network", dir / "in.qrl"}, all[k]);
    EXPECT_TRUE(r.json == reference.json) << all[k].name << ": " << first_difference(reference.json, r.json);
  }
}

}  // namespace
