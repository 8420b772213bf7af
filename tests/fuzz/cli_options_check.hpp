#pragma once
// What qrl-stiffness's option parsing must do with any argument vector (tests/fuzz/
// fuzz_cli_options.cpp runs it under libFuzzer; tests/app/cli_options_corpus_test.cpp replays the
// seed corpus and the inputs that ever failed, tests/fuzz/regressions/cli_options/):
//   - refuse with CLI::ParseError (CLI11: unknown option, missing value, not in a set) or
//     qrl::InvalidInput (qrl::internal::NumberOptions, the cross-option checks, validate() of the
//     lattice), with a non-empty message; a NumberOptions refusal names the option and says what
//     is allowed — never another exception, a crash, a hang or a sanitizer report;
//   - or accept, and then every value lies in its documented range (README "Options").
// A broken rule throws qrl_fuzz::Violation.
//
// The option table is the tool's own (qrl::internal::StiffnessCommandLine, app/stiffness_options),
// so that the parsing layer runs in-process, thousands of times a second, and so are the checks
// after parsing (StiffnessCommandLine::check_options, which the tool runs too).
// tests/cli/cli_refusal_test.cpp checks the real binary at every boundary.
#include <CLI/CLI.hpp>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli_numbers.hpp"
#include "app/resources.hpp"
#include "app/stiffness_options.hpp"
#include "fuzz/violation.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace qrl_fuzz {

enum class CliOutcome { accepted, help, parse_error, invalid_input };

inline void require(bool ok, const std::string& rule) {
  if (!ok) throw Violation(rule);
}

// Parses args (without the program name) as qrl-stiffness does; checks the rules above.
inline CliOutcome check_cli_arguments(const std::vector<std::string>& args) {
  qrl::internal::StiffnessCommandLine cli;
  auto& [lattice, solver, numbers, network_file, write_network, json_file, components, solver_name,
         method, load_cases, history_file, write_lammps, write_xyz, write_vtk, strain, tol,
         max_steps, realizations, threads, mass, quiet, app] = cli;
  std::vector<std::string> argv_text = {"qrl-stiffness"};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  try {
    app.parse(static_cast<int>(argv_text.size()), argv.data());
  } catch (const CLI::CallForHelp&) {
    require(!app.help().empty(), "an empty --help");
    return CliOutcome::help;
  } catch (const CLI::ParseError& e) {
    require(std::string(e.what()).size() > 0, "a CLI11 refusal without a message");
    return CliOutcome::parse_error;
  }

  // The checks after parsing: the tool's check_options(), step by step, so that a number's refusal
  // can be told from the others (the file options' only look at the file system).
  try {
    cli.check_files();
    try {
      numbers.convert();
    } catch (const qrl::InvalidInput& e) {
      const std::string m = e.what();
      require(m.rfind("--", 0) == 0 && m.find(" = '") != std::string::npos &&
                  m.find(": allowed is ") != std::string::npos,
              "a number refusal that does not name the option, the value and what is allowed: " + m);
      throw;
    }
    cli.check_combinations();
  } catch (const qrl::InvalidInput& e) {
    require(std::string(e.what()).size() > 0, "an empty refusal");
    return CliOutcome::invalid_input;
  }

  // Accepted: every value in its range.
  require(lattice.cells >= 1 && lattice.cells <= qrl::internal::kMaxCells, "cells out of range");
  require(std::isfinite(lattice.kdev) && lattice.kdev >= 0 && lattice.kdev < 1, "kdev out of range");
  require(std::isfinite(lattice.a_cut) && lattice.a_cut > 0, "acut out of range");
  require(std::isfinite(lattice.c_L) && lattice.c_L > 0, "cL out of range");
  require(std::isfinite(lattice.d) && lattice.d > 0, "d out of range");
  require(std::isfinite(mass) && mass > 0, "mass out of range");
  require(std::isfinite(lattice.c_phi0), "cphi0 not finite");
  require(std::isfinite(lattice.L_min) && lattice.L_min >= 0, "lmin out of range");
  if (network_file.empty()) {
    require(lattice.L_min <= lattice.a_cut, "lmin above acut");
    require(lattice.cells * std::sqrt(2.0) >= 2 * lattice.a_cut, "box below twice the cutoff");
  }
  require(realizations >= 1 && realizations <= 1000000, "realizations out of range");
  require(threads >= 0 && threads <= 4096, "threads out of range");
  require(solver.cg_tolerance > 0 && solver.cg_tolerance < 1, "cg-tol out of range");
  require(strain > 0 && strain <= 0.1, "strain out of range");
  require(tol > 0 && tol < 1, "tol out of range");
  require(max_steps >= 1000, "max-steps out of range");
  require(components == "all" || components == "cubic", "components not in its set");
  require(solver_name == "auto" || solver_name == "cholmod" || solver_name == "cg", "solver not in its set");
  require(method == "static" || method == "dynamic" || method == "nonlinear", "method not in its set");
  require(load_cases == "paper" || load_cases == "all", "load-cases not in its set");
  for (const char* flag : {"--network", "--json", "--write-network", "--write-lammps", "--write-xyz",
                           "--write-vtk", "--history"})
    for (const auto& value : app.get_option(flag)->results())
      require(!value.empty() && value[0] != '-', std::string(flag) + " accepted an empty or option-like name");
  return CliOutcome::accepted;
}

// The fuzzer's input as arguments: one per line ('\n'), a final newline optional.
inline std::vector<std::string> arguments_from_bytes(const char* data, std::size_t size) {
  std::vector<std::string> args;
  std::string current;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == '\n') {
      args.push_back(current);
      current.clear();
    } else {
      current.push_back(data[i]);
    }
  }
  if (!current.empty()) args.push_back(current);
  return args;
}

}  // namespace qrl_fuzz
