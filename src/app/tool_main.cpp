#include "app/tool_main.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <iostream>
#include <new>
#include <string>

#include "app/atomic_file.hpp"
#include "app/resources.hpp"
#include "linalg/ranks.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// Under MPI, ranks other than 0 print nothing: their standard output and error go to /dev/null.
// Returns a descriptor of the original standard error, for a failure of this rank alone.
int quiet_unless_root() {
  if (this_rank() == 0) return STDERR_FILENO;
  const int saved = ::dup(STDERR_FILENO);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) {
    std::fflush(stdout);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    ::close(null);
  }
  return saved >= 0 ? saved : STDERR_FILENO;
}

// Writes the pieces as one line with write(2), allocating nothing: the message of a run that ran
// out of memory must still get out.
void write_line(int fd, std::initializer_list<const char*> pieces) {
  std::cerr.flush();
  for (const char* piece : pieces) {
    for (size_t at = 0, size = std::strlen(piece); at < size;) {
      const ssize_t n = ::write(fd, piece + at, size - at);
      if (n <= 0) return;
      at += static_cast<size_t>(n);
    }
  }
  (void)!::write(fd, "\n", 1);
}

}  // namespace

int tool_main(const char* name, int (*run)(int, char**), int argc, char** argv) {
  remove_temporaries_on_signals();
  const RankSession ranks(&argc, &argv);
  const int error_fd = quiet_unless_root();
  // Says "<name>: <kind><what>" and gives the exit code. Under MPI an error that every rank raised
  // together (Shared, linalg/ranks.hpp) is said by rank 0 only (the others' standard error is
  // /dev/null); an error of this rank alone is said by it, and stops the other ranks, which could
  // be waiting for it in a collective call, with the same exit code.
  const auto say = [&](int code, const char* kind, const char* what, const std::exception& e) {
    const bool shared = dynamic_cast<const SharedAcrossRanks*>(&e) != nullptr;
    const bool alone = rank_count() > 1 && !shared;
    write_line(alone ? error_fd : STDERR_FILENO, {name, ": ", kind, what});
    if (alone) abort_all_ranks(code);
    return code;
  };
  const auto fail = [&](int code, const char* kind, const std::exception& e) { return say(code, kind, e.what(), e); };
  try {
    return run(argc, argv);
  } catch (const InvalidInput& e) {
    return fail(2, "invalid input: ", e);
  } catch (const UnstableLattice& e) {
    return fail(3, "unstable lattice: ", e);
  } catch (const SolverFailure& e) {
    return fail(4, "solver failure: ", e);
  } catch (const std::bad_alloc& e) {
    try {
      const std::string message = out_of_memory_message(e);
      return say(1, "", message.c_str(), e);
    } catch (const std::bad_alloc&) {
      return fail(1, "out of memory: ", e);  // no memory left even for the message's text
    }
  } catch (const std::exception& e) {
    return fail(1, "error: ", e);
  }
}

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const char* name,
                                      const char* see) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": " << e.what() << " (" << see << ")\n";
    return 2;
  }
  return std::nullopt;
}

}  // namespace qrl::internal
