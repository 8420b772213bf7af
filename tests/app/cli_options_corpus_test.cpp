// Replays the option parser's fuzz inputs in the normal test suite (and so also under the
// sanitizers of the ASan build): every file of tests/fuzz/corpus/cli_options/ (the seed corpus,
// one argument per line) and tests/fuzz/regressions/cli_options/ (inputs that once broke a rule or
// crashed) must follow the rules of tests/fuzz/cli_options_check.hpp. Plus a few direct cases of
// the rules, with the outcome each must have.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/cli_options_check.hpp"

namespace {

namespace fs = std::filesystem;
using qrl_fuzz::check_cli_arguments;
using qrl_fuzz::CliOutcome;

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string().front() != '.') files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void replay(const fs::path& dir, std::size_t at_least) {
  const auto files = files_in(dir);
  EXPECT_GE(files.size(), at_least) << dir;
  for (const auto& f : files) {
    const std::string bytes = slurp(f);
    try {
      check_cli_arguments(qrl_fuzz::arguments_from_bytes(bytes.data(), bytes.size()));
    } catch (const std::exception& e) {
      ADD_FAILURE() << f << ": " << e.what();
    }
  }
}

TEST(CliOptionsCorpus, SeedsFollowTheRules) {
  replay(fs::path(QRL_SOURCE_DIR) / "tests/fuzz/corpus/cli_options", 10);
}

TEST(CliOptionsCorpus, RegressionsFollowTheRules) {
  replay(fs::path(QRL_SOURCE_DIR) / "tests/fuzz/regressions/cli_options", 0);
}

TEST(CliOptionsRules, OutcomesOfTypicalArguments) {
  EXPECT_EQ(check_cli_arguments({}), CliOutcome::accepted);
  EXPECT_EQ(check_cli_arguments({"--kdev", "0.67", "--cells", "3"}), CliOutcome::accepted);
  EXPECT_EQ(check_cli_arguments({"--help"}), CliOutcome::help);
  EXPECT_EQ(check_cli_arguments({"--bogus"}), CliOutcome::parse_error);
  EXPECT_EQ(check_cli_arguments({"--solver", "lu"}), CliOutcome::parse_error);
  EXPECT_EQ(check_cli_arguments({"--cells"}), CliOutcome::parse_error);
  EXPECT_EQ(check_cli_arguments({"--cells", "0"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--cells", "2"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--kdev", "nan"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--lmin", "2"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--network", "x", "--seed", "3"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--network", "x", "--lmin", "5"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--network", "x", "--threads", "2"}), CliOutcome::accepted);
  EXPECT_EQ(check_cli_arguments({"--strain", "0.01"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--method", "dynamic", "--strain", "0.01"}), CliOutcome::accepted);
  EXPECT_EQ(check_cli_arguments({"--seed", "18446744073709551615"}), CliOutcome::accepted);
  EXPECT_EQ(check_cli_arguments({"--seed", "18446744073709551616"}), CliOutcome::invalid_input);
  // File names (issue 11): empty, option-like, a directory, an output that is the input.
  EXPECT_EQ(check_cli_arguments({"--json", ""}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--json", "-q"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--write-vtk", "/"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--network", "x", "--json", "./x"}), CliOutcome::invalid_input);
  EXPECT_EQ(check_cli_arguments({"--network", "x", "--json", "y"}), CliOutcome::accepted);
}

TEST(CliOptionsRules, ArgumentsAreLinesOfTheInput) {
  const std::string bytes = "--cells\n3\n\n--kdev\n0.5";
  EXPECT_EQ(qrl_fuzz::arguments_from_bytes(bytes.data(), bytes.size()),
            (std::vector<std::string>{"--cells", "3", "", "--kdev", "0.5"}));
}

}  // namespace
