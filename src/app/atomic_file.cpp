#include "app/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <ostream>
#include <random>
#include <sstream>
#include <streambuf>
#include <string>
#include <vector>

#include "app/child_process.hpp"
#include "app/gnuplot.hpp"
#include "parallel/ranks.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// Temporary names registered for removal on a signal. Fixed-size, lock-free slots so a signal
// handler may read them. A slot is claimed (kClaimed) before its name is copied and published
// (kReady) after, so a handler never reads a name that is being written.
constexpr int kSlots = 16;
constexpr int kNameLength = 4096;
enum SlotState : int { kFree = 0, kClaimed = 1, kReady = 2 };
std::array<std::atomic<int>, kSlots> slot_state{};
char slot_name[kSlots][kNameLength];
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler reads the slot states");

int register_temporary(const std::string& name) {
  if (name.size() + 1 > static_cast<size_t>(kNameLength)) return -1;
  for (int s = 0; s < kSlots; ++s) {
    int expected = kFree;
    if (slot_state[s].compare_exchange_strong(expected, kClaimed)) {
      std::memcpy(slot_name[s], name.c_str(), name.size() + 1);
      slot_state[s].store(kReady);
      return s;
    }
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot >= 0) slot_state[slot].store(kFree);
}

std::string temporary_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  std::random_device rd;
  return dir + "." + base + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(rd());
}

// A stream buffer over a file descriptor that keeps the errno of the first failing write(2), so
// that the message gives the system's reason (ENOSPC, EIO, ...) and not whatever errno holds later.
class FdBuffer : public std::streambuf {
 public:
  explicit FdBuffer(int fd) : fd_(fd), buffer_(1 << 16) { setp(buffer_.data(), buffer_.data() + buffer_.size()); }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    if (error_ != 0) return false;
    const char* p = pbase();
    size_t left = static_cast<size_t>(pptr() - pbase());
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        return false;
      }
      p += n;
      left -= static_cast<size_t>(n);
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return true;
  }
  int fd_;
  int error_ = 0;
  std::vector<char> buffer_;
};

// The files written so far by this process, for the message when a later one fails.
std::mutex written_mutex;
std::vector<std::string> written;

std::string failure(const std::string& what, const std::string& path, const std::string& reason) {
  std::string message = what + " '" + path + "': " + reason;
  std::lock_guard<std::mutex> lock(written_mutex);
  if (!written.empty()) {
    message += " (already written:";
    for (size_t k = 0; k < written.size(); ++k) message += (k ? ", " : " ") + written[k];
    message += ")";
  }
  return message;
}

// Calls write on a stream over fd and flushes it; throws qrl::Error naming path and the reason when
// a write to fd fails.
void write_to(int fd, const std::string& path, const std::function<void(std::ostream&)>& write) {
  FdBuffer buffer(fd);
  std::ostream out(&buffer);
  try {
    write(out);
  } catch (...) {
    // A writer that gives up because its stream failed (qrl::write_network does) would hide the
    // reason: the failed write(2) is the cause.
    if (buffer.error() == 0) throw;
  }
  out.flush();
  if (!out)
    throw Error(failure("cannot write", path,
                        buffer.error() != 0 ? std::strerror(buffer.error()) : "the output stream failed"));
}

extern "C" void remove_temporaries_and_exit(int signal) {
  kill_child_processes();  // gnuplot first: it writes into the plot folder
  remove_plot_folder();
  remove_pending_temporaries();
  ::_exit(128 + signal);
}

}  // namespace

void remove_pending_temporaries() noexcept {
  for (int s = 0; s < kSlots; ++s)
    if (slot_state[s].load() == kReady) ::unlink(slot_name[s]);
}

void remove_temporaries_on_signals() {
  struct sigaction action {};
  action.sa_handler = remove_temporaries_and_exit;
  sigfillset(&action.sa_mask);  // one handler at a time: a second signal waits for the _exit
  for (const int signal : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::sigaction(signal, &action, nullptr);
}

std::string final_target(const std::string& path) {
  namespace fs = std::filesystem;
  std::string target = path;
  for (int hop = 0; hop < 40; ++hop) {  // 40: the kernel's limit on links in one lookup
    struct stat st {};
    if (::lstat(target.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return target;
    std::error_code ec;
    const fs::path link = fs::read_symlink(target, ec);
    if (ec) return target;  // the write reports the reason
    target = link.is_absolute() ? link.string() : (fs::path(target).parent_path() / link).string();
  }
  throw Error("cannot write '" + path + "': " + std::strerror(ELOOP));
}

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  if (path.empty()) throw Error("cannot write a file with an empty name");
  // Under MPI only rank 0 writes (every rank holds the same results, issue 17).
  if (this_rank() != 0) return;
  const std::string target = final_target(path);
  struct stat st {};
  const bool exists = ::lstat(target.c_str(), &st) == 0;
  const int lstat_error = errno;
  if (!exists && lstat_error != ENOENT) throw Error(failure("cannot write", path, std::strerror(lstat_error)));
  if (exists && S_ISDIR(st.st_mode)) throw Error(failure("cannot write", path, "it is a directory"));
  if (exists && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))) {
    // Replacing /dev/null or a pipe by a regular file would break it for everyone: write into it.
    const int fd = ::open(target.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
      const int e = errno;
      throw Error(failure("cannot open", path, std::strerror(e)));
    }
    try {
      write_to(fd, path, write);
    } catch (...) {
      ::close(fd);
      throw;
    }
    if (::close(fd) != 0) {
      const int e = errno;
      if (e != EINTR) throw Error(failure("cannot write", path, std::strerror(e)));
    }
  } else if (exists && !S_ISREG(st.st_mode)) {
    throw Error(failure("cannot write", path, "it is not a regular file, a character device or a FIFO"));
  } else {
    const std::string tmp = temporary_name(target);
    const int slot = register_temporary(tmp);
    int fd = -1;
    try {
      fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd < 0) {
        const int e = errno;
        throw Error(failure("cannot create", path, std::strerror(e)));
      }
      if (exists) (void)::fchmod(fd, st.st_mode & 07777);  // the replaced file's permissions
      write_to(fd, path, write);
      // On disk before the rename, so that a crash leaves the old file or the whole new one.
      if (::fsync(fd) != 0) {
        const int e = errno;
        if (e != EINVAL) throw Error(failure("cannot write", path, std::strerror(e)));
      }
      const int closed = ::close(fd);
      const int close_error = errno;
      fd = -1;
      if (closed != 0 && close_error != EINTR) throw Error(failure("cannot write", path, std::strerror(close_error)));
      if (std::rename(tmp.c_str(), target.c_str()) != 0) {
        const int e = errno;
        throw Error(failure("cannot move the finished file into", path, std::strerror(e)));
      }
    } catch (...) {
      if (fd >= 0) ::close(fd);
      ::unlink(tmp.c_str());
      unregister_temporary(slot);
      throw;
    }
    unregister_temporary(slot);
  }
  std::lock_guard<std::mutex> lock(written_mutex);
  written.push_back(path);
}

std::string file_contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace qrl::internal
