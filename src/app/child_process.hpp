#pragma once
// Child processes of a tool (gnuplot, qrl-bench's measuring workers) that must not outlive it. A
// signal that ends the tool ends them too: its handler calls kill_child_processes(). And when the
// tool dies without a handler (SIGKILL), the kernel kills them (PR_SET_PDEATHSIG).
#include <signal.h>
#include <sys/types.h>

struct rusage;

namespace qrl::internal {

// Blocks SIGINT, SIGTERM and SIGHUP while alive, so that a handler never runs between two steps
// that must happen together (creating a temporary and registering it for removal, say).
class TerminationSignalsBlocked {
 public:
  TerminationSignalsBlocked();
  ~TerminationSignalsBlocked();
  TerminationSignalsBlocked(const TerminationSignalsBlocked&) = delete;
  TerminationSignalsBlocked& operator=(const TerminationSignalsBlocked&) = delete;

 private:
  sigset_t previous_;
};

// fork(), the child registered before any handler can run. In the child: SIGINT, SIGTERM and
// SIGHUP back at their default action (unless ignored), not blocked, and SIGKILL when the parent
// dies. Returns what fork() returns; throws qrl::Error if it fails.
pid_t fork_child();

// Waits for a child of fork_child() (through EINTR) and forgets it; returns the waitpid status.
int wait_child(pid_t pid, rusage* usage = nullptr);

// For signal handlers (async-signal-safe): SIGKILL every registered child and reap it.
void kill_child_processes() noexcept;

}  // namespace qrl::internal
