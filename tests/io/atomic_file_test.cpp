// qrl::internal::write_file_atomically: a file is replaced only by a complete new one. A writer
// that throws or fails half way, a folder that does not exist, a target that cannot be replaced,
// and a signal (SIGINT, SIGTERM) that arrives while the file is being written all leave the old
// file as it was and no temporary file beside it.
#include "io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <csignal>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "qrl/error.hpp"

namespace {

namespace fs = std::filesystem;
using qrl::internal::write_file_atomically;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "qrl-atomic-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    target_ = (dir_ / "out.json").string();
    std::ofstream(target_) << kOld;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  void expect_untouched() const {
    EXPECT_EQ(slurp(target_), kOld);
    EXPECT_EQ(names_in(dir_), std::set<std::string>{"out.json"});
  }
  static constexpr const char* kOld = "old content\n";
  fs::path dir_;
  std::string target_;
};

TEST_F(AtomicFile, ReplacesTheFileAndLeavesNothingElse) {
  write_file_atomically(target_, [](std::ostream& out) { out << "new content\n"; });
  EXPECT_EQ(slurp(target_), "new content\n");
  EXPECT_EQ(names_in(dir_), std::set<std::string>{"out.json"});
}

TEST_F(AtomicFile, CreatesANewFileAndWritesThroughARelativePath) {
  const fs::path old_cwd = fs::current_path();
  fs::current_path(dir_);
  write_file_atomically("fresh.txt", [](std::ostream& out) { out << "x"; });
  fs::current_path(old_cwd);
  EXPECT_EQ(slurp(dir_ / "fresh.txt"), "x");
  EXPECT_EQ(names_in(dir_), (std::set<std::string>{"out.json", "fresh.txt"}));
}

TEST_F(AtomicFile, AWriterThatThrowsHalfWayLeavesTheOldFile) {
  struct Stop : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  EXPECT_THROW(write_file_atomically(target_,
                                     [](std::ostream& out) {
                                       out << std::string(1 << 20, 'x');  // past any buffer
                                       out.flush();
                                       throw Stop("half way");
                                     }),
               Stop);
  expect_untouched();
}

TEST_F(AtomicFile, AStreamThatFailsHalfWayIsAnErrorAndLeavesTheOldFile) {
  try {
    write_file_atomically(target_, [](std::ostream& out) {
      out << "half";
      out.setstate(std::ios::badbit);  // as a full disk would
    });
    FAIL() << "no error";
  } catch (const qrl::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '" + target_ + "'"), std::string::npos) << e.what();
  }
  expect_untouched();
}

TEST_F(AtomicFile, AMissingFolderIsAnError) {
  const std::string path = (dir_ / "no" / "such" / "out.json").string();
  try {
    write_file_atomically(path, [](std::ostream& out) { out << "x"; });
    FAIL() << "no error";
  } catch (const qrl::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create '" + path + "'"), std::string::npos) << e.what();
  }
  expect_untouched();
}

TEST_F(AtomicFile, ATargetThatCannotBeReplacedIsAnErrorAndLeavesNoTemporary) {
  fs::create_directory(dir_ / "folder");
  const std::string path = (dir_ / "folder").string();
  EXPECT_THROW(write_file_atomically(path, [](std::ostream& out) { out << "x"; }), qrl::Error);
  EXPECT_TRUE(fs::is_directory(path));
  EXPECT_TRUE(fs::is_empty(path));
  EXPECT_EQ(names_in(dir_), (std::set<std::string>{"out.json", "folder"}));
}

// The signal handler of qrl-stiffness (tools/qrl_stiffness.cpp), as a child process would have
// it.
extern "C" void remove_and_exit(int signal) {
  qrl::internal::remove_pending_temporaries();
  ::_exit(128 + signal);
}

// A child process writes the target, and in the middle of it (a megabyte flushed, so the
// temporary file exists with content) tells the parent and waits; the parent checks that the
// temporary file is there, then sends the signal.
class AtomicFileSignal : public AtomicFile, public ::testing::WithParamInterface<int> {};

TEST_P(AtomicFileSignal, InTheMiddleOfAWriteLeavesTheOldFileAndNoTemporary) {
  const int signal = GetParam();
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    std::signal(SIGINT, remove_and_exit);
    std::signal(SIGTERM, remove_and_exit);
    try {
      write_file_atomically(target_, [&](std::ostream& out) {
        out << std::string(1 << 20, 'x');
        out.flush();
        const char byte = 'w';
        if (::write(ready[1], &byte, 1) != 1) ::_exit(90);
        for (int i = 0; i < 600; ++i) ::usleep(100000);  // a minute at most
        ::_exit(91);                                     // the signal never came
      });
    } catch (...) {
      ::_exit(92);
    }
    ::_exit(93);
  }
  ::close(ready[1]);
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1) << "the child did not start writing";
  ::close(ready[0]);
  // The write is in progress: the temporary file is beside the target, named .out.json.tmp.*.
  std::string temporary;
  for (const auto& name : names_in(dir_))
    if (name.rfind(".out.json.tmp.", 0) == 0) temporary = name;
  EXPECT_FALSE(temporary.empty()) << "no temporary file while writing";
  if (!temporary.empty()) {
    EXPECT_EQ(fs::file_size(dir_ / temporary), std::uintmax_t{1} << 20);
  }
  EXPECT_EQ(slurp(target_), kOld) << "the target changed before the write was complete";
  ASSERT_EQ(::kill(child, signal), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 128 + signal);
  expect_untouched();
}

INSTANTIATE_TEST_SUITE_P(Signals, AtomicFileSignal, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(info.param == SIGINT ? "SIGINT" : "SIGTERM");
                         });

// A signal after the file was written and renamed removes nothing: the new file stays.
TEST_F(AtomicFile, ASignalAfterTheWriteKeepsTheNewFile) {
  write_file_atomically(target_, [](std::ostream& out) { out << "new\n"; });
  qrl::internal::remove_pending_temporaries();
  EXPECT_EQ(slurp(target_), "new\n");
  EXPECT_EQ(names_in(dir_), std::set<std::string>{"out.json"});
}

}  // namespace
