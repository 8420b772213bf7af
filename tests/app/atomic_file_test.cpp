// qrl::internal::write_file_atomically: a file is replaced only by a complete new one. A writer
// that throws or fails half way, a folder that does not exist, a target that cannot be replaced,
// and a signal (SIGINT, SIGTERM, SIGHUP) that arrives while the file is being written all leave
// the old file as it was and no temporary file beside it. What is not a regular file is never
// replaced by one: a symbolic link stays a link, a FIFO or character device is written in place.
#include "app/atomic_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <csignal>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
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

TEST_F(AtomicFile, ADirectoryIsRefusedAndLeftAsItWas) {
  fs::create_directory(dir_ / "folder");
  const std::string path = (dir_ / "folder").string();
  try {
    write_file_atomically(path, [](std::ostream& out) { out << "x"; });
    FAIL() << "no error";
  } catch (const qrl::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '" + path + "': it is a directory"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::is_directory(path));
  EXPECT_TRUE(fs::is_empty(path));
  EXPECT_EQ(names_in(dir_), (std::set<std::string>{"out.json", "folder"}));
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
    qrl::internal::remove_temporaries_on_signals();  // as every qrl tool does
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

INSTANTIATE_TEST_SUITE_P(Signals, AtomicFileSignal, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(info.param == SIGINT    ? "SIGINT"
                                              : info.param == SIGTERM ? "SIGTERM"
                                                                      : "SIGHUP");
                         });

// A signal after the file was written and renamed removes nothing: the new file stays.
TEST_F(AtomicFile, ASignalAfterTheWriteKeepsTheNewFile) {
  write_file_atomically(target_, [](std::ostream& out) { out << "new\n"; });
  qrl::internal::remove_pending_temporaries();
  EXPECT_EQ(slurp(target_), "new\n");
  EXPECT_EQ(names_in(dir_), std::set<std::string>{"out.json"});
}


// Symbolic links stay links: the file at the end of the chain gets the content (relative links
// are relative to the link's folder), and a dangling link creates its target.
TEST_F(AtomicFile, ASymlinkStaysALinkAndItsTargetGetsTheContent) {
  fs::create_directory(dir_ / "sub");
  fs::create_symlink("out.json", dir_ / "link.json");
  fs::create_symlink("../link.json", dir_ / "sub" / "chain.json");  // sub/chain -> link -> out
  write_file_atomically((dir_ / "sub" / "chain.json").string(), [](std::ostream& out) { out << "new\n"; });
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.json"));
  EXPECT_TRUE(fs::is_symlink(dir_ / "sub" / "chain.json"));
  EXPECT_EQ(fs::read_symlink(dir_ / "link.json"), fs::path("out.json"));
  EXPECT_EQ(slurp(target_), "new\n");
  EXPECT_EQ(names_in(dir_), (std::set<std::string>{"out.json", "link.json", "sub"}));
  EXPECT_EQ(names_in(dir_ / "sub"), std::set<std::string>{"chain.json"});

  fs::create_symlink("sub/fresh.json", dir_ / "dangling.json");
  write_file_atomically((dir_ / "dangling.json").string(), [](std::ostream& out) { out << "x"; });
  EXPECT_TRUE(fs::is_symlink(dir_ / "dangling.json"));
  EXPECT_EQ(slurp(dir_ / "sub" / "fresh.json"), "x");
  EXPECT_EQ(names_in(dir_ / "sub"), (std::set<std::string>{"chain.json", "fresh.json"}));
}

TEST_F(AtomicFile, ALoopOfLinksIsAnError) {
  fs::create_symlink("b", dir_ / "a");
  fs::create_symlink("a", dir_ / "b");
  EXPECT_THROW(write_file_atomically((dir_ / "a").string(), [](std::ostream& out) { out << "x"; }),
               qrl::Error);
  EXPECT_TRUE(fs::is_symlink(dir_ / "a"));
  EXPECT_TRUE(fs::is_symlink(dir_ / "b"));
}

// The replaced file keeps its permissions.
TEST_F(AtomicFile, AReplacedFileKeepsItsMode) {
  fs::permissions(target_, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  write_file_atomically(target_, [](std::ostream& out) { out << "new\n"; });
  EXPECT_EQ(fs::status(target_).permissions(),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
}

bool is_a_fifo(const fs::path& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}
bool is_a_character_device(const fs::path& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

// Writes "through the pipe" into a FIFO in dir and reads it back: true when the FIFO was written in
// place (and is still a FIFO). The tests below write the system's devices only after this, so that
// a broken write_file_atomically run as root can never replace /dev/null by a regular file.
::testing::AssertionResult fifo_is_written_in_place(const fs::path& dir) {
  const fs::path fifo = dir / "pipe";
  if (::mkfifo(fifo.c_str(), 0600) != 0) return ::testing::AssertionFailure() << "mkfifo failed";
  // Held open for reading and writing, so that the writer's open does not wait for a reader;
  // the content fits the pipe's buffer.
  const int fd = ::open(fifo.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return ::testing::AssertionFailure() << "cannot open the FIFO";
  try {
    write_file_atomically(fifo.string(), [](std::ostream& out) { out << "through the pipe"; });
  } catch (const std::exception& e) {
    ::close(fd);
    return ::testing::AssertionFailure() << e.what();
  }
  char buffer[64] = {};
  const ssize_t n = ::read(fd, buffer, sizeof buffer);
  ::close(fd);
  const bool still_fifo = is_a_fifo(fifo);
  fs::remove(fifo);
  if (!still_fifo) return ::testing::AssertionFailure() << "the FIFO was replaced";
  if (n < 0 || std::string(buffer, static_cast<size_t>(n)) != "through the pipe")
    return ::testing::AssertionFailure() << "the FIFO did not get the content";
  return ::testing::AssertionSuccess();
}

TEST_F(AtomicFile, AFifoIsWrittenInPlace) {
  EXPECT_TRUE(fifo_is_written_in_place(dir_));
  expect_untouched();
}

TEST_F(AtomicFile, DevNullIsWrittenInPlaceAndStaysACharacterDevice) {
  ASSERT_TRUE(fifo_is_written_in_place(dir_));
  if (!is_a_character_device("/dev/null")) GTEST_SKIP() << "no /dev/null here";
  struct stat before {}, after {};
  ASSERT_EQ(::lstat("/dev/null", &before), 0);
  write_file_atomically("/dev/null", [](std::ostream& out) { out << std::string(1 << 20, 'x'); });
  ASSERT_EQ(::lstat("/dev/null", &after), 0);
  EXPECT_TRUE(S_ISCHR(after.st_mode));
  EXPECT_EQ(after.st_rdev, before.st_rdev);
  EXPECT_EQ(after.st_ino, before.st_ino);
  // A link to it, too (the link stays a link).
  fs::create_symlink("/dev/null", dir_ / "null");
  write_file_atomically((dir_ / "null").string(), [](std::ostream& out) { out << "x"; });
  EXPECT_TRUE(fs::is_symlink(dir_ / "null"));
  EXPECT_TRUE(is_a_character_device("/dev/null"));
}

// A write error names the file and the system's reason, also when the writer gives up on its own
// (qrl::write_network throws when its stream fails), and the files written before.
TEST_F(AtomicFile, AFullDeviceIsAnErrorNamingTheFileTheReasonAndWhatWasWritten) {
  ASSERT_TRUE(fifo_is_written_in_place(dir_));
  if (!is_a_character_device("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  write_file_atomically(target_, [](std::ostream& out) { out << "written first\n"; });
  for (const bool writer_gives_up : {false, true}) {
    try {
      write_file_atomically("/dev/full", [&](std::ostream& out) {
        out << std::string(1 << 20, 'x');
        if (writer_gives_up && !out) throw std::runtime_error("writing the network failed");
      });
      FAIL() << "no error";
    } catch (const qrl::Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("cannot write '/dev/full': " + std::string(std::strerror(ENOSPC))), std::string::npos) << what;
      EXPECT_NE(what.find("already written:"), std::string::npos) << what;
      EXPECT_NE(what.find(target_), std::string::npos) << what;
    }
  }
  EXPECT_TRUE(is_a_character_device("/dev/full"));
}

// A regular file that cannot be written (here: larger than RLIMIT_FSIZE allows, which also holds
// for root) is an error naming the file and the reason (EFBIG), and leaves the old file and no
// temporary. In a child process, so that the limit is its own.
TEST_F(AtomicFile, AFailingWriteNamesTheFileAndTheReasonAndLeavesTheOldFile) {
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fds[0]);
    std::signal(SIGXFSZ, SIG_IGN);  // then write(2) fails with EFBIG instead of killing
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(90);
    std::string message = "no error";
    try {
      write_file_atomically(target_, [](std::ostream& out) { out << std::string(1 << 20, 'x'); });
    } catch (const qrl::Error& e) {
      message = e.what();
    }
    if (::write(pipe_fds[1], message.data(), message.size()) < 0) ::_exit(91);
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  std::string message;
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;) message.append(buffer, static_cast<size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_NE(message.find("cannot write '" + target_ + "': " + std::strerror(EFBIG)), std::string::npos) << message;
  expect_untouched();
}

// Without write permission on the folder (not for root, who has it anyway).
TEST_F(AtomicFile, AFolderWithoutWritePermissionNamesTheFileAndTheReason) {
  if (::geteuid() == 0) GTEST_SKIP() << "root may write any folder";
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
  std::string message;
  try {
    write_file_atomically(target_, [](std::ostream& out) { out << "x"; });
  } catch (const qrl::Error& e) {
    message = e.what();
  }
  fs::permissions(dir_, fs::perms::owner_all);
  EXPECT_NE(message.find("cannot create '" + target_ + "': " + std::strerror(EACCES)), std::string::npos) << message;
  expect_untouched();
}

}  // namespace
