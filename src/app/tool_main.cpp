#include "app/tool_main.hpp"

#include "app/output_paths.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "app/atomic_file.hpp"
#include "app/resources.hpp"
#include "parallel/ranks.hpp"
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

// FNV-1a, 64 bits: a fingerprint to compare runs by, not a defence against forgery.
struct Fingerprint {
  std::uint64_t value = 14695981039346656037ull;
  void add(const char* bytes, size_t size) {
    for (size_t i = 0; i < size; ++i) value = (value ^ static_cast<unsigned char>(bytes[i])) * 1099511628211ull;
  }
  void add(const std::string& text) {
    const std::uint64_t size = text.size();  // with its length, so that "ab","c" is not "a","bc"
    add(reinterpret_cast<const char*>(&size), sizeof size);
    add(text.data(), text.size());
  }
  void add_file(const std::string& path) {
    struct stat status {};
    if (::stat(path.c_str(), &status) == 0 && S_ISREG(status.st_mode)) add(file_contents(path));
  }
};

// The options whose file the tools read (the inputs of their check_file_options). Every other file
// option names an output, which exists only where rank 0 wrote it before: on ranks without a
// shared file system its contents would differ between ranks.
bool reads_its_file(const std::string& option) {
  for (const char* input : {"--network", "--from-csv", "--replot"})
    if (option == input) return true;
  return false;
}

// Every rank must run the same command on the same input, or a study would mix realizations of
// different lattices, or a rank read past what another sent (issue 25). Compared by a fingerprint
// of the tool, its arguments, the contents of every file an input option names (`--network F` or
// `--network=F`) and PETSC_OPTIONS (the solver's settings). Collective; refuses on every rank.
void require_same_run_on_every_rank(const char* name, int argc, char** argv) {
  if (rank_count() == 1) return;
  Fingerprint run;
  run.add(name);
  for (int i = 1; i < argc; ++i) {
    const std::string argument = argv[i];
    run.add(argument);
    const size_t equals = argument.find('=');
    if (equals != std::string::npos && reads_its_file(argument.substr(0, equals)))
      run.add_file(argument.substr(equals + 1));
    else if (i > 1 && reads_its_file(argv[i - 1]))
      run.add_file(argument);
  }
  const char* petsc_options = std::getenv("PETSC_OPTIONS");
  run.add(petsc_options ? petsc_options : "");
  const std::vector<std::string> all = all_gather(std::to_string(run.value));
  for (size_t r = 1; r < all.size(); ++r)
    if (all[r] != all[0])
      throw Shared<InvalidInput>("rank " + std::to_string(r) +
                                 " was started with another command line, input file or PETSC_OPTIONS than "
                                 "rank 0: every rank must run the same command on the same input");
}

// How long a rank that failed waits for the others to fail too (every_rank_fails_within): long
// enough for ranks refusing the same command line at slightly different times, short for a rank
// that failed alone and must stop the others.
constexpr double kFailureWaitSeconds = 10;

}  // namespace

int tool_main(const char* name, int (*run)(int, char**), int argc, char** argv) {
  remove_temporaries_on_signals();
  const RankSession ranks(&argc, &argv);
  const int error_fd = quiet_unless_root();
  // Says "<name>: <kind><what>" and gives the exit code. Under MPI an error that every rank raised
  // together (Shared, parallel/ranks.hpp, or any that every rank reaches within kFailureWaitSeconds:
  // a refusal of the command line or of the memory estimate) is said by rank 0 only (the others'
  // standard error is /dev/null); an error of this rank alone is said by it, and stops the other
  // ranks, which could be waiting for it in a collective call, with the same exit code.
  const auto say = [&](int code, const char* kind, const char* what, const std::exception& e) {
    const bool together = dynamic_cast<const SharedAcrossRanks*>(&e) != nullptr ||
                          every_rank_fails_within(kFailureWaitSeconds);
    write_line(together ? STDERR_FILENO : error_fd, {name, ": ", kind, what});
    if (!together) abort_all_ranks(code);
    return code;
  };
  const auto fail = [&](int code, const char* kind, const std::exception& e) { return say(code, kind, e.what(), e); };
  try {
    require_same_run_on_every_rank(name, argc, argv);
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

std::optional<int> parse_and_check(CLI::App& app, int argc, char** argv, const char* name, const char* see,
                                   const std::vector<std::string>& inputs, const std::vector<std::string>& outputs,
                                   const NumberOptions& numbers) {
  if (const auto stop = parse_command_line(app, argc, argv, name, see)) return stop;
  check_file_options(app, inputs, outputs);
  numbers.convert();
  return std::nullopt;
}

}  // namespace qrl::internal
