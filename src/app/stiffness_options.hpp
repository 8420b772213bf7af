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

  // The file options' checks (check_file_options), right after parsing.
  void check_files() const;
};

}  // namespace qrl::internal
