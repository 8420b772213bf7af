// qrl-bench --targets reads each command's JSON as an earlier build may have written it (issue 25,
// item 14): a missing or null key is "–" in the table and the run goes on; a value of another type
// fails that row only, naming the file and the key; a command's stderr is shown escaped. The
// commands here are stand-in scripts in a folder given as the build (as --baseline DIR is).
#include "qrl_bench/bench_targets.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using qrl::internal::BenchTarget;
using qrl::internal::BenchTargetRow;

class BenchTargets : public testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = testing::TempDir() + "bench_targets_test_XXXXXX";
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // A stand-in `tool` that writes `json` to its --json file, `err` to stderr, and exits `code`.
  void stand_in(const std::string& tool, const std::string& json, const std::string& err = "", int code = 0) {
    const std::string path = dir_ + "/" + tool;
    {
      std::ofstream out(path);
      out << "#!/bin/sh\n"
          << "while [ $# -gt 0 ]; do\n"
          << "  if [ \"$1\" = --json ]; then cat > \"$2\" <<'EOF'\n" << json << "\nEOF\n  fi\n  shift\n"
          << "done\n"
          << "printf '" << err << "' >&2\n"
          << "exit " << code << "\n";
    }
    ASSERT_EQ(::chmod(path.c_str(), 0755), 0);
  }

  // The first qrl-stiffness case (or the qrl-calibrate one), run once with the stand-in.
  BenchTargetRow run(const std::string& tool = "qrl-stiffness") {
    for (const BenchTarget& t : qrl::internal::performance_targets(20))
      if (t.tool == tool) return qrl::internal::run_bench_target(t, dir_, "baseline", 1);
    ADD_FAILURE() << "no case of " << tool;
    return {};
  }

  static std::string printed(const BenchTargetRow& row) {
    std::ostringstream out;
    qrl::internal::print_bench_target_row(out, row);
    return out.str();
  }

  std::string dir_;
};

TEST_F(BenchTargets, TheLargestErrorEstimateOrADashWhereOneIsMissing) {
  stand_in("qrl-stiffness",
           R"({"realizations": [{"diagnostics": {"error_estimate": 1e-13}}, {"diagnostics": {"error_estimate": 3e-13}}]})");
  BenchTargetRow row = run();
  EXPECT_EQ(row.failure, "");
  EXPECT_EQ(row.error_estimate, 3e-13);
  EXPECT_NE(printed(row).find("  3.0e-13\n"), std::string::npos) << printed(row);
  // Milestone 1's JSON had no error estimate; a later one may hold null for one realization.
  for (const char* json : {R"({"realizations": [{"diagnostics": {"residual": 1e-15}}]})",
                           R"({"realizations": [{"diagnostics": {"error_estimate": 1e-13}}, {"diagnostics": {"error_estimate": null}}]})",
                           R"({"realizations": [{"diagnostics": null}]})", R"({"C": []})"}) {
    stand_in("qrl-stiffness", json);
    row = run();
    EXPECT_EQ(row.failure, "") << json;
    EXPECT_TRUE(std::isnan(row.error_estimate)) << json;
    const std::string line = printed(row);
    EXPECT_NE(line.find("  –\n"), std::string::npos) << json << "\n" << line;
    EXPECT_EQ(line.find("failed"), std::string::npos) << line;
  }
}

TEST_F(BenchTargets, MissingKeysOfTheCalibrationAreDashes) {
  stand_in("qrl-calibrate", R"({"lmin": 1.5, "cphi0": null, "calibration": {"achieved": {}}})");
  const BenchTargetRow row = run("qrl-calibrate");
  EXPECT_EQ(row.failure, "");
  EXPECT_EQ(row.answer, "lmin 1.5, cphi0 –, nu –");
}

TEST_F(BenchTargets, AValueOfAnotherTypeFailsTheRowNamingFileAndKey) {
  stand_in("qrl-stiffness", R"({"realizations": [{"diagnostics": {"error_estimate": "small"}}]})");
  BenchTargetRow row = run();
  EXPECT_NE(row.failure.find(dir_ + "/qrl-stiffness --json "), std::string::npos) << row.failure;
  EXPECT_NE(row.failure.find("the key /realizations/0/diagnostics/error_estimate holds string, expected a number"),
            std::string::npos)
      << row.failure;
  stand_in("qrl-stiffness", R"({"realizations": {"0": 1}})");
  row = run();
  EXPECT_NE(row.failure.find("the key /realizations holds object, expected an array"), std::string::npos) << row.failure;
  stand_in("qrl-stiffness", R"({"realizations": [{"diagnostics": [1]}]})");
  row = run();
  EXPECT_NE(row.failure.find("the key /realizations/0/diagnostics holds array, expected an object with the key error_estimate"),
            std::string::npos)
      << row.failure;
  stand_in("qrl-stiffness", "{\"realizations\": [");
  row = run();
  EXPECT_NE(row.failure.find("out.json: not valid JSON"), std::string::npos) << row.failure;
}

TEST_F(BenchTargets, AFailedCommandsStderrIsEscaped) {
  stand_in("qrl-stiffness", "{}", "bad \\033[2J\\007 line\\nnext\\n", 2);
  const BenchTargetRow row = run();
  EXPECT_EQ(row.failure.find_first_of("\x1b\x07"), std::string::npos) << row.failure;
  EXPECT_NE(row.failure.find("exit 2: bad \\x1b[2J\\x07 line\nnext\n"), std::string::npos) << row.failure;
}

}  // namespace
