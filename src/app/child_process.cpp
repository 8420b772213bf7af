#include "app/child_process.hpp"

#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// Lock-free slots (0 = free) that a signal handler may read.
constexpr int kSlots = 16;
std::array<std::atomic<pid_t>, kSlots> children{};
static_assert(std::atomic<pid_t>::is_always_lock_free, "a signal handler reads the slots");

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

sigset_t termination_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : kSignals) sigaddset(&set, s);
  return set;
}

void remember(pid_t pid) {
  for (auto& slot : children) {
    pid_t expected = 0;
    if (slot.compare_exchange_strong(expected, pid)) return;
  }
  // More children at once than slots: this one is still killed by PR_SET_PDEATHSIG when the
  // tool dies, just not reaped by the handler.
}

void forget(pid_t pid) {
  for (auto& slot : children) {
    pid_t expected = pid;
    if (slot.compare_exchange_strong(expected, 0)) return;
  }
}

}  // namespace

TerminationSignalsBlocked::TerminationSignalsBlocked() {
  const sigset_t set = termination_signals();
  ::pthread_sigmask(SIG_BLOCK, &set, &previous_);
}

TerminationSignalsBlocked::~TerminationSignalsBlocked() {
  ::pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
}

pid_t fork_child() {
  const pid_t parent = ::getpid();
  sigset_t previous;
  const sigset_t set = termination_signals();
  ::pthread_sigmask(SIG_BLOCK, &set, &previous);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The parent's handlers would remove the parent's temporaries.
    for (int s : kSignals) {
      struct sigaction current {};
      if (::sigaction(s, nullptr, &current) == 0 && current.sa_handler != SIG_IGN)
        ::signal(s, SIG_DFL);
    }
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(128 + SIGKILL);  // the parent died before prctl
    ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    return 0;
  }
  const int error = errno;
  if (pid > 0) remember(pid);
  ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (pid < 0) throw Error(std::string("cannot start a child process: fork: ") + std::strerror(error));
  return pid;
}

int wait_child(pid_t pid, rusage* usage) {
  int status = 0;
  while (::wait4(pid, &status, 0, usage) < 0) {
    if (errno != EINTR) {
      const int error = errno;
      forget(pid);
      throw Error(std::string("waiting for a child process: ") + std::strerror(error));
    }
  }
  forget(pid);
  return status;
}

void kill_child_processes() noexcept {
  for (auto& slot : children) {
    const pid_t pid = slot.load();
    if (pid <= 0) continue;
    ::kill(pid, SIGKILL);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
}

}  // namespace qrl::internal
