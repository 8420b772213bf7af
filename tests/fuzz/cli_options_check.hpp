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
// The option table is a copy of the one in tools/qrl_stiffness.cpp's run() (same flags, same
// NumberOptions calls and ranges, same CLI11 checks, same post-parse checks), so that the parsing
// layer can run in-process, thousands of times a second, without touching the tool while other
// work goes on in it. tests/cli/cli_refusal_test.cpp checks the real binary at every boundary; a
// flag added to the tool should be added here too.
#include <CLI/CLI.hpp>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli_numbers.hpp"
#include "app/output_paths.hpp"
#include "fuzz/violation.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace qrl_fuzz {

enum class CliOutcome { accepted, help, parse_error, invalid_input };

inline void require(bool ok, const std::string& rule) {
  if (!ok) throw Violation(rule);
}

// qrl-stiffness's option table and the values it fills (the variables of the tool's run()).
struct StiffnessCli {
  qrl::QrlParameters lattice;
  qrl::StaticOptions solver;
  qrl::internal::NumberOptions numbers;
  std::string network_file, write_network, json_file, components = "all", solver_name = "auto";
  std::string method = "static", load_cases = "paper", history_file;
  std::string write_lammps, write_xyz, write_vtk;
  double strain = 1e-4, tol = 1e-8;
  int max_steps = 200000;
  int realizations = 10, threads = 0;
  double mass = 1.0;
  bool quiet = false;
  CLI::App app{"qrl-stiffness (fuzzed copy of the option table)"};

  StiffnessCli() {
    app.set_help_flag("-h,--help", "Print this help and exit");
    numbers.add_int(app, "--cells", lattice.cells, "FCC cells per box side N (box N*sqrt(2)*d)",
                    "integer >= 1 with N*sqrt(2) >= 2*acut", 1, 100000, true);
    numbers.add_real(app, "--kdev", lattice.kdev, "displacement amplitude k_dev = 1 - d_min/d",
                     "0 <= kdev < 1", [](double v) { return v >= 0 && v < 1; }, true);
    numbers.add_real(app, "--acut", lattice.a_cut, "bond cutoff a_cut, in units of d", "acut > 0", [](double v) { return v > 0; }, true);
    numbers.add_real(app, "--cL", lattice.c_L, "bond stiffness scale c_L (c_ij = c_L*d/d_ij)", "1e-50 <= cL <= 1e50", [](double v) { return v >= 1e-50 && v <= 1e50; }, true);
    numbers.add_real(app, "--d", lattice.d, "nearest-neighbour distance d (length unit)", "1e-50 <= d <= 1e50", [](double v) { return v >= 1e-50 && v <= 1e50; }, true);
    numbers.add_real(app, "--mass", mass, "particle mass m (dynamic method)", "mass > 0", [](double v) { return v > 0; }, false);
    numbers.add_real(app, "--cphi0", lattice.c_phi0,
                     "angular stiffness c_phi0, in units of cL*d^2 (0: no angle springs)",
                     "-1e8 <= cphi0 <= 1e8", [](double v) { return std::abs(v) <= 1e8; }, true);
    numbers.add_real(app, "--lmin", lattice.L_min,
                     "angle springs on triangles with all sides in (lmin, acut), in units of d",
                     "0 <= lmin <= acut", [](double v) { return v >= 0; }, true);
    numbers.add_uint64(app, "--seed", lattice.seed, "random seed; realization r uses (seed, r)", true);
    numbers.add_int(app, "--realizations", realizations, "number of realizations", "integer >= 1",
                    1, 1000000, true);
    numbers.add_int(app, "--threads", threads, "worker threads (0: all cores)", "integer >= 0", 0,
                    4096, false);
    numbers.add_real(app, "--cg-tol", solver.cg_tolerance,
                     "CG relative residual tolerance; the promised relative error of C is 100*tol^2 (estimated for every result, exit 4 when not met)", "0 < cg-tol < 1", [](double v) { return v > 0 && v < 1; }, false);
    app.add_option("--network", network_file, "read the network from FILE");
    app.add_option("--write-network", write_network, "write the network to FILE");
    app.add_option("--write-lammps", write_lammps, "LAMMPS data file");
    app.add_option("--write-xyz", write_xyz, "extended XYZ");
    app.add_option("--write-vtk", write_vtk, "legacy VTK");
    app.add_option("--json", json_file, "write the results as JSON to FILE");
    app.add_option("--components", components, "all or cubic")
        ->check(CLI::IsMember({"all", "cubic"}))
        ->capture_default_str();
    app.add_option("--solver", solver_name, "auto, cholmod, cg")
        ->check(CLI::IsMember({"auto", "cholmod", "cg"}))
        ->capture_default_str();
    app.add_option("--method", method, "static, dynamic, nonlinear")
        ->check(CLI::IsMember({"static", "dynamic", "nonlinear"}))
        ->capture_default_str();
    numbers.add_real(app, "--strain", strain, "dynamic, nonlinear: applied strain eps",
                     "0 < strain <= 0.1", [](double v) { return v > 0 && v <= 0.1; }, false);
    numbers.add_real(app, "--tol", tol, "dynamic, nonlinear: tolerance", "0 < tol < 1",
                     [](double v) { return v > 0 && v < 1; }, false);
    numbers.add_int(app, "--max-steps", max_steps,
                    "dynamic: step limit per load case; nonlinear: iteration limit per solve",
                    "integer >= 1000", 1000, INT_MAX, false);
    app.add_option("--load-cases", load_cases, "paper or all")
        ->check(CLI::IsMember({"paper", "all"}))
        ->capture_default_str();
    app.add_option("--history", history_file, "dynamic: stress history CSV");
    app.add_flag("-q,--quiet", quiet, "no progress on stderr");
  }
};

// Parses args (without the program name) as qrl-stiffness does; checks the rules above.
inline CliOutcome check_cli_arguments(const std::vector<std::string>& args) {
  StiffnessCli cli;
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

  // The checks after parsing, in the tool's order (the file options' only look at the file system).
  try {
    qrl::internal::check_file_options(app, {"--network"},
                                      {"--json", "--write-network", "--write-lammps", "--write-xyz",
                                       "--write-vtk", "--history"});
    try {
      numbers.convert();
    } catch (const qrl::InvalidInput& e) {
      const std::string m = e.what();
      require(m.rfind("--", 0) == 0 && m.find(" = '") != std::string::npos &&
                  m.find(": allowed is ") != std::string::npos,
              "a number refusal that does not name the option, the value and what is allowed: " + m);
      throw;
    }
    for (const char* flag : {"--strain", "--tol", "--max-steps", "--load-cases", "--history"})
      if (method == "static" && app.count(flag) > 0)
        throw qrl::InvalidInput(std::string(flag) + " applies to --method dynamic or nonlinear only");
    if (method == "nonlinear" && app.count("--history") > 0)
      throw qrl::InvalidInput("--history applies to --method dynamic only");
    if (method != "static" && app.count("--components") > 0)
      throw qrl::InvalidInput("--components applies to --method static only; use --load-cases");
    if (!network_file.empty()) {
      const auto given = numbers.given_generator_options();
      if (!given.empty()) throw qrl::InvalidInput("--network conflicts with " + given);
    } else {
      qrl::internal::settle_default_lmin(lattice, app.count("--lmin") > 0, lattice.a_cut,
                                         lattice.c_phi0 != 0);
      qrl::validate(lattice);
    }
  } catch (const qrl::InvalidInput& e) {
    require(std::string(e.what()).size() > 0, "an empty refusal");
    return CliOutcome::invalid_input;
  }

  // Accepted: every value in its range.
  require(lattice.cells >= 1 && lattice.cells <= 100000, "cells out of range");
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
