// Replays the network reader's fuzz inputs in the normal test suite (and so also under the
// sanitizers of the ASan build): every file of tests/fuzz/corpus/network_reader/ (the seed corpus)
// and tests/fuzz/regressions/network_reader/ (inputs that once broke a rule or crashed) must be
// read by the rules of tests/fuzz/network_reader_check.hpp: refused with InvalidInput naming the
// source, or accepted, valid, and written and read back exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/network_reader_check.hpp"

namespace {

namespace fs = std::filesystem;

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
    try {
      qrl_fuzz::check_network_input(slurp(f));
    } catch (const std::exception& e) {
      ADD_FAILURE() << f << ": " << e.what();
    }
  }
}

TEST(NetworkIoCorpus, SeedsFollowTheRules) {
  replay(fs::path(QRL_SOURCE_DIR) / "tests/fuzz/corpus/network_reader", 10);
}

TEST(NetworkIoCorpus, RegressionsFollowTheRules) {
  replay(fs::path(QRL_SOURCE_DIR) / "tests/fuzz/regressions/network_reader", 0);
}

// The example networks of data/ are valid inputs that go through the same rules.
TEST(NetworkIoCorpus, DataNetworksAreReadAndRoundTrip) {
  replay(fs::path(QRL_SOURCE_DIR) / "data/networks", 1);
}

}  // namespace
