#include "app/gnuplot.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/atomic_file.hpp"
#include "app/child_process.hpp"
#include "common/text.hpp"
#include "parallel/ranks.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// The folder in use and its files, for a signal handler: fixed storage, published through
// atomics (a name is complete before the count or state that makes it visible). One folder at a
// time (a tool draws one plot at a time); a second one at the same time is still removed by its
// destructor, only not on a signal.
constexpr int kFiles = 8;
constexpr std::size_t kNameLength = 4096;
enum FolderState : int { kFree = 0, kClaimed = 1, kReady = 2 };
std::atomic<int> folder_state{kFree};
std::atomic<int> file_count{0};
char folder_name[kNameLength];
char file_names[kFiles][kNameLength];
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler reads the state");

bool plain_name(const std::string& name) {
  if (name.empty() || name[0] == '.') return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) return false;
  return true;
}

}  // namespace

std::string gnuplot_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'')
      out += "''";
    else if (u < 0x20 || u == 0x7f)
      out += ' ';
    else
      out += c;
  }
  return out + "'";
}

GnuplotFolder::GnuplotFolder() {
  const char* base = std::getenv("TMPDIR");
  std::string pattern = std::string(base && *base ? base : "/tmp") + "/qrl-plot-XXXXXX";
  // Created and registered in one step as far as a signal can tell.
  TerminationSignalsBlocked blocked;
  if (::mkdtemp(pattern.data()) == nullptr)
    throw Error("cannot create a temporary folder for the plot (" + pattern + "): " + std::strerror(errno));
  folder_ = pattern;
  int expected = kFree;
  if (folder_.size() < kNameLength && folder_state.compare_exchange_strong(expected, kClaimed)) {
    std::memcpy(folder_name, folder_.c_str(), folder_.size() + 1);
    file_count.store(0);
    folder_state.store(kReady);
    slot_ = 0;
  }
}

GnuplotFolder::~GnuplotFolder() {
  std::error_code ignored;
  std::filesystem::remove_all(folder_, ignored);
  if (slot_ >= 0) {
    file_count.store(0);
    folder_state.store(kFree);
  }
}

std::string GnuplotFolder::path(const std::string& name) {
  if (!plain_name(name)) throw Error("internal: not a plain plot file name: '" + name + "'");
  const std::string full = folder_ + "/" + name;
  for (const auto& f : files_)
    if (f == name) return full;
  files_.push_back(name);
  const int n = file_count.load();
  if (slot_ >= 0 && n < kFiles && full.size() < kNameLength) {
    std::memcpy(file_names[n], full.c_str(), full.size() + 1);
    file_count.store(n + 1);
  }
  return full;
}

void GnuplotFolder::write(const std::string& name, const std::string& content) {
  std::ofstream out(path(name), std::ios::binary | std::ios::trunc);
  out << content;
  out.flush();
  if (!out) throw Error("cannot write the plot file " + name + " in " + folder_ + ": " + std::strerror(errno));
}

void GnuplotFolder::render_png(const std::string& script, const std::string& output) {
  if (this_rank() != 0) return;  // only rank 0 writes outputs (issue 17)
  write("plot.gp", script);
  const std::string log = path("gnuplot.log");
  const std::string image = path(kImage);
  // Everything the child needs is ready before fork: it only makes system calls.
  const char* folder = folder_.c_str();
  const char* log_path = log.c_str();
  char* argv[] = {const_cast<char*>("gnuplot"), const_cast<char*>("plot.gp"), nullptr};
  const pid_t pid = fork_child();
  if (pid == 0) {
    const int fd = ::open(log_path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    if (::chdir(folder) != 0) ::_exit(126);
    ::execvp("gnuplot", argv);
    ::_exit(127);
  }
  const int status = wait_child(pid);
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  if (rc == 127) throw Error("cannot run gnuplot (is it installed and on PATH?)");
  std::error_code error;
  if (rc != 0 || !std::filesystem::exists(image, error) || std::filesystem::file_size(image, error) == 0)
    throw Error("gnuplot failed (exit " + std::to_string(rc) + "): " + escaped_lines(file_contents(log)));
  const std::string bytes = file_contents(image);
  write_file_atomically(output, [&](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

void remove_plot_folder() noexcept {
  if (folder_state.load() != kReady) return;
  const int n = file_count.load();
  for (int f = 0; f < n && f < kFiles; ++f) ::unlink(file_names[f]);
  ::rmdir(folder_name);
}

}  // namespace qrl::internal
