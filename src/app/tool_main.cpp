#include "app/tool_main.hpp"

#include <exception>
#include <iostream>
#include <new>

#include "app/atomic_file.hpp"
#include "app/resources.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

int tool_main(const char* name, int (*run)(int, char**), int argc, char** argv) {
  remove_temporaries_on_signals();
  try {
    return run(argc, argv);
  } catch (const InvalidInput& e) {
    std::cerr << name << ": invalid input: " << e.what() << "\n";
    return 2;
  } catch (const UnstableLattice& e) {
    std::cerr << name << ": unstable lattice: " << e.what() << "\n";
    return 3;
  } catch (const SolverFailure& e) {
    std::cerr << name << ": solver failure: " << e.what() << "\n";
    return 4;
  } catch (const std::bad_alloc& e) {
    std::cerr << name << ": " << out_of_memory_message(e) << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 1;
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
