#include "app/stiffness_options.hpp"

#include <climits>
#include <cmath>

#include "app/option_groups.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

StiffnessCommandLine::StiffnessCommandLine() {
  app.set_help_flag("-h,--help", "Print this help and exit");
  add_lattice_size_options(app, numbers, lattice);
  add_lattice_scale_options(app, numbers, lattice);
  numbers.add_real(app, "--mass", mass, "particle mass m (dynamic method)", "mass > 0", [](double v) { return v > 0; }, false);
  add_cphi0_option(app, numbers, lattice);
  add_lmin_option(app, numbers, lattice);
  numbers.add_uint64(app, "--seed", lattice.seed, "random seed; realization r uses (seed, r)", true);
  numbers.add_int(app, "--realizations", realizations, "number of realizations",
                  1, 1000000, true);
  add_threads_option(app, numbers, threads);
  add_cg_tol_option(app, numbers, solver);
  app.add_option("--network", network_file,
                 "read the network from FILE (qrl-network v1) instead of generating one");
  app.add_option("--write-network", write_network,
                 "write the network (realization 0) to FILE in qrl-network v1");
  app.add_option("--write-lammps", write_lammps,
                 "write the network (realization 0) to FILE as a LAMMPS data file (atom_style "
                 "angle, or bond without angle springs; bond/angle_style harmonic; mass --mass)");
  app.add_option("--write-xyz", write_xyz,
                 "write the particles (realization 0) to FILE as extended XYZ (OVITO), with "
                 "their coordination");
  app.add_option("--write-vtk", write_vtk,
                 "write the network (realization 0) to FILE as legacy VTK POLYDATA (a line per "
                 "bond; bonds across the boundary end at an extra image point)");
  app.add_option("--json", json_file, "write the results as JSON to FILE");
  app.add_option("--components", components,
                 "all: the full 6x6 C, C11 C12 C44 its cubic averages; cubic: only the paper's "
                 "C11 = C_11, C12 = (C_21 + C_31)/2, C44 = C_66 (strains e11, e22+e33, e12), every "
                 "other entry of C and the Voigt/Reuss/Hill moduli and A_U null")
      ->check(CLI::IsMember({"all", "cubic"}))
      ->capture_default_str();
  add_solver_option(app, solver_name);
  app.add_option("--method", method,
                 "static: exact linear response; dynamic: the paper's leapfrog relaxation with "
                 "friction; nonlinear: Ceres minimisation at +-strain and +-2 strain, extrapolated central differences")
      ->check(CLI::IsMember({"static", "dynamic", "nonlinear"}))
      ->capture_default_str();
  numbers.add_real(app, "--strain", strain, "dynamic, nonlinear: applied strain eps",
                   "0 < strain <= 0.1", [](double v) { return v > 0 && v <= 0.1; }, false);
  numbers.add_real(app, "--tol", tol,
                   "dynamic: relative change of the stress over the last 1000 steps; nonlinear: "
                   "residual force relative to the initial one (default there 1e-10)",
                   "0 < tol < 1", [](double v) { return v > 0 && v < 1; }, false);
  numbers.add_int(app, "--max-steps", max_steps,
                  "dynamic: step limit per load case; nonlinear: iteration limit per solve",
                  1000, INT_MAX, false);
  app.add_option("--load-cases", load_cases,
                 "dynamic, nonlinear: paper (strains e11 and e12: columns 1 and 6 of C as "
                 "measured, the others null; C11 = C_11, C12 = (C_21 + C_31)/2, C44 = C_66; "
                 "Voigt/Reuss/Hill moduli and A_U null) or all (six strains, full C, C11 C12 C44 "
                 "its cubic averages)")
      ->check(CLI::IsMember({"paper", "all"}))
      ->capture_default_str();
  app.add_option("--history", history_file,
                 "dynamic: write the stress against time (CSV, every 100 steps) to FILE");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");
}

void StiffnessCommandLine::check_options() {
  check_files();
  numbers.convert();
  check_combinations();
}

void StiffnessCommandLine::check_files() const {
  check_file_options(app, {"--network"},
                     {"--json", "--write-network", "--write-lammps", "--write-xyz", "--write-vtk",
                      "--history"});
}

void StiffnessCommandLine::check_combinations() {
  for (const char* flag : {"--strain", "--tol", "--max-steps", "--load-cases", "--history"})
    if (method == "static" && app.count(flag) > 0)
      throw InvalidInput(std::string(flag) + " applies to --method dynamic or nonlinear only");
  if (method == "nonlinear" && app.count("--history") > 0)
    throw InvalidInput("--history applies to --method dynamic only");
  if (method != "static" && app.count("--components") > 0)
    throw InvalidInput("--components applies to --method static only; use --load-cases");
  if (!network_file.empty()) {
    const std::string given = numbers.given_generator_options();
    if (!given.empty())
      throw InvalidInput("--network conflicts with " + given +
                         ": a network read from a file is one realization, its springs are "
                         "those in the file");
  } else {
    settle_default_lmin(lattice, app.count("--lmin") > 0, lattice.a_cut, lattice.c_phi0 != 0);
    validate(lattice);
  }
}

}  // namespace qrl::internal
