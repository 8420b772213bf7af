#pragma once
// qrl-stiffness's command line: the values its options fill and the one table that declares them
// (help texts, defaults, allowed ranges). The tool parses with it, and so does its fuzz target
// (tests/fuzz/cli_options_check.hpp), which thereby checks the tool's real option table.
#include <CLI/CLI.hpp>
#include <string>

#include "app/cli_numbers.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::internal {

struct StiffnessCommandLine {
  QrlParameters lattice;
  StaticOptions solver;
  NumberOptions numbers;
  std::string network_file, write_network, json_file, components = "all", solver_name = "auto";
  std::string method = "static", load_cases = "paper", history_file;
  std::string write_lammps, write_xyz, write_vtk;
  double strain = 1e-4, tol = 1e-8;
  int max_steps = 200000;
  int realizations = 10, threads = 0;
  double mass = 1.0;
  bool quiet = false;
  CLI::App app{"qrl-stiffness: effective elastic stiffness of a quasi-random lattice (Tsaplin & "
             "Kuzkin 2018) or of a periodic spring network read from a file.\nLengths and "
             "stiffnesses in the units of --d and --cL; moduli in c_L/d."};

  // Declares every option on `app` (its options point into this object: it stays where it is).
  StiffnessCommandLine();
  StiffnessCommandLine(const StiffnessCommandLine&) = delete;
  StiffnessCommandLine& operator=(const StiffnessCommandLine&) = delete;

  // Every check after parsing, in this order, each throwing qrl::InvalidInput with its message: the
  // file options (check_file_options), the numbers (NumberOptions::convert: the option, its value
  // and what is allowed), the options of one method only, and then either the generator options
  // against --network or, for a generated lattice, the default L_min settled and the lattice
  // validated. The tool runs it, and the fuzz target its three steps: one set of checks for both.
  void check_options();
  void check_files() const;          // step 1
  // step 2: numbers.convert()
  void check_combinations();         // step 3
};

}  // namespace qrl::internal
