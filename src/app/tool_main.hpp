#pragma once
// The main() of every qrl tool: the shared signal handler (temporaries, plot folder, children),
// then run(argc, argv), with the README's exit codes: 2 invalid input, 3 unstable or floppy,
// 4 a solver did not converge or missed its promised accuracy, 1 out of memory or any other
// failure; each message prefixed with the tool's name.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/cli_numbers.hpp"

namespace qrl::internal {

int tool_main(const char* name, int (*run)(int, char**), int argc, char** argv);

// What a refusal of the command line points to, after the tool's name and CLI11's message.
inline constexpr const char* kSeeHelp = "see --help";
inline constexpr const char* kSeeHelpRanges = "see --help for every option and its allowed range";

// Parses the command line into `app`, the one parse of every tool: --help prints the help to
// stdout, exit code 0; a command line CLI11 refuses (unknown option, missing value, not in a set)
// prints "<name>: <CLI11's message> (<see>)" to stderr, exit code 2. Returns that exit code when
// the tool must stop, nothing when it goes on.
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const char* name,
                                      const char* see);

// The start of most tools: parse_command_line, then the file options checked (check_file_options:
// `inputs` readable, `outputs` writable) and the numbers converted and checked
// (NumberOptions::convert, throwing qrl::InvalidInput).
std::optional<int> parse_and_check(CLI::App& app, int argc, char** argv, const char* name, const char* see,
                                   const std::vector<std::string>& inputs, const std::vector<std::string>& outputs,
                                   const NumberOptions& numbers);

}  // namespace qrl::internal
