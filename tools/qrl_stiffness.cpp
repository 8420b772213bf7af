// qrl-stiffness: the effective elastic stiffness of a quasi-random lattice (or of any periodic
// spring network read from a file). A thin layer: parse and validate options, call the library,
// print and write the results. Exit codes: 0 done, 2 invalid input, 3 unstable or floppy
// lattice, 4 a solver did not converge, 1 any other failure (e.g. an output file not writable).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <unistd.h>

#include "app/atomic_file.hpp"
#include "app/blas_startup.hpp"
#include "app/cli_numbers.hpp"
#include "app/json_report.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/table.hpp"
#include "app/tool_main.hpp"
#include "io/export_lammps.hpp"
#include "io/export_vtk.hpp"
#include "io/export_xyz.hpp"
#include "io/network_file.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network_io.hpp"

namespace {

// --method dynamic|nonlinear: the cross-checks of qrl/cross_checks.hpp, one realization after the
// other, in the shape of a static ensemble result (so the table and the JSON keys are the same).
// diagnostics: solver = the method, iterations = steps (dynamic) or minimiser iterations,
// residual = the largest final relative stress change (dynamic) or relative residual force
// (nonlinear), rcond = NaN. With the paper's load cases only columns ε_11 and ε_12 of C are
// measured: the others are NaN (null in the JSON), and so are the smallest eigenvalue, max|C − Cᵀ|
// and the moduli that need the full C; C11, C12, C44 are the paper's (qrl::PaperConstants).
struct CrossCheck {
  std::string method;  // "dynamic" or "nonlinear"
  qrl::DynamicOptions dynamic;
  qrl::NonlinearOptions nonlinear;
  std::vector<qrl::DynamicCheckpoint> history;  // dynamic, every realization
  std::vector<int> history_realization;
  std::string description;  // the JSON "method"
  double time_step = 0, friction = 0;  // dynamic, as resolved (the same for every realization)
};

// C as reported: all six load cases give the full (symmetrized) C; the paper's two give only the
// measured columns, as measured (the rest NaN), and C11, C12, C44 by the paper's definition.
void set_measured(qrl::StiffnessResult& s, qrl::LoadCases cases, const qrl::Matrix6d& C,
                  const qrl::Matrix6d& columns) {
  s.complete = cases == qrl::LoadCases::all;
  s.C = s.complete ? C : columns;
  s.paper = qrl::paper_constants(s.C);
}

qrl::RealizationResult cross_check_one(const qrl::Network& network, int index, CrossCheck& check) {
  qrl::RealizationResult r;
  r.index = index;
  r.particles = network.particle_count();
  r.bonds = static_cast<long>(network.bonds().size());
  r.angles = static_cast<long>(network.angles().size());
  auto& d = r.stiffness.diagnostics;
  d.rcond = std::numeric_limits<double>::quiet_NaN();
  double wall = 0;
  if (check.method == "dynamic") {
    const qrl::DynamicResult dyn = qrl::dynamic_stiffness(network, check.dynamic);
    set_measured(r.stiffness, check.dynamic.load_cases, dyn.C, dyn.columns);
    d.solver = "dynamic";
    d.iterations = static_cast<int>(std::min<long>(dyn.total_steps, INT_MAX));
    for (const auto& run : dyn.runs) d.residual = std::max(d.residual, run.relative_change);
    d.asymmetry = dyn.asymmetry;
    for (const auto& c : dyn.history) {
      check.history.push_back(c);
      check.history_realization.push_back(index);
    }
    check.description = "dynamic: leapfrog with viscous friction (Tsaplin & Kuzkin 2018)";
    check.time_step = dyn.time_step;
    check.friction = dyn.friction;
    wall = dyn.wall_seconds;
  } else {
    const qrl::NonlinearResult non = qrl::nonlinear_stiffness(network, check.nonlinear);
    set_measured(r.stiffness, check.nonlinear.load_cases, non.C, non.columns);
    d.solver = non.formulation;
    for (const auto& s : non.solves) {
      d.iterations += s.iterations;
      d.residual = std::max(d.residual, s.relative_force);
    }
    d.asymmetry = non.asymmetry;
    d.error_estimate = non.error_estimate;
    d.solver_error = non.solver_error;
    check.description = "nonlinear: " + non.formulation + ", central differences";
    wall = non.wall_seconds;
  }
  if (r.stiffness.complete)
    d.min_eigenvalue_C = Eigen::SelfAdjointEigenSolver<qrl::Matrix6d>(r.stiffness.C).eigenvalues()(0);
  else
    d.min_eigenvalue_C = d.asymmetry = std::numeric_limits<double>::quiet_NaN();
  r.stiffness.timings.solve = wall;
  r.stiffness.timings.total = wall;
  r.moduli = qrl::analyze(r.stiffness);
  return r;
}

void write_history(std::ostream& out, const CrossCheck& check) {
  out << "realization,voigt,strain,step,time,wall_s,s11,s22,s33,s23,s13,s12,"
         "C1J,C2J,C3J,C4J,C5J,C6J,relative_change\n";
  for (size_t k = 0; k < check.history.size(); ++k) {
    const auto& c = check.history[k];
    out << fmt::format("{},{},{:.17g},{},{:.17g},{:.6f}", check.history_realization[k], c.voigt + 1,
                       c.strain, c.step, c.time, c.wall_seconds);
    for (int i = 0; i < 6; ++i) out << fmt::format(",{:.17g}", c.stress(i));
    for (int i = 0; i < 6; ++i) out << fmt::format(",{:.17g}", c.column(i));
    out << fmt::format(",{:.6g}\n", c.relative_change);
  }
}

int run(int argc, char** argv) {
  qrl::QrlParameters lattice;
  qrl::StaticOptions solver;
  qrl::internal::NumberOptions numbers;
  std::string network_file, write_network, json_file, components = "all", solver_name = "auto";
  std::string method = "static", load_cases = "paper", history_file;
  double strain = 1e-4, tol = 1e-8;
  int max_steps = 200000;
  int realizations = 10, threads = 0;
  double mass = 1.0;
  bool quiet = false;

  CLI::App app{"qrl-stiffness: effective elastic stiffness of a quasi-random lattice (Tsaplin & "
               "Kuzkin 2018) or of a periodic spring network read from a file.\nLengths and "
               "stiffnesses in the units of --d and --cL; moduli in c_L/d."};
  app.set_help_flag("-h,--help", "Print this help and exit");
  numbers.add_int(app, "--cells", lattice.cells, "FCC cells per box side N (box N*sqrt(2)*d)",
                  qrl::internal::kCellsAllowed, 1, qrl::internal::kMaxCells, true);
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
  numbers.add_int(app, "--threads", threads, "threads in all, BLAS and OpenMP included (0: all cores)", "integer >= 0", 0,
                  4096, false);
  numbers.add_real(app, "--cg-tol", solver.cg_tolerance,
                   "CG relative residual tolerance; the promised relative error of C is 100*tol^2 (estimated for every result, exit 4 when not met)", "0 < cg-tol < 1", [](double v) { return v > 0 && v < 1; }, false);
  app.add_option("--network", network_file,
                 "read the network from FILE (qrl-network v1) instead of generating one");
  app.add_option("--write-network", write_network,
                 "write the network (realization 0) to FILE in qrl-network v1");
  std::string write_lammps, write_xyz, write_vtk;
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
  app.add_option("--solver", solver_name,
                 "linear solver: auto (CG; CHOLMOD below 3000 unknowns, and up to 60000 "
                 "unknowns when some stiffness is negative, to prove stability), cholmod, cg")
      ->check(CLI::IsMember({"auto", "cholmod", "cg"}))
      ->capture_default_str();
  app.add_option("--method", method,
                 "static: exact linear response; dynamic: the paper's leapfrog relaxation with "
                 "friction; nonlinear: Ceres minimisation at +-strain, central differences")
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
                  "integer >= 1000", 1000, INT_MAX, false);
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

  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-stiffness",
                                                          qrl::internal::kSeeHelpRanges))
    return *stop;
  qrl::internal::check_file_options(app, {"--network"},
                                    {"--json", "--write-network", "--write-lammps", "--write-xyz",
                                     "--write-vtk", "--history"});

  numbers.convert();  // throws qrl::InvalidInput naming the option and its range
  if (threads > 0) qrl::limit_solver_threads(threads);
  solver.components = components == "cubic" ? qrl::Components::cubic : qrl::Components::all;
  solver.solver = solver_name == "cholmod" ? qrl::LinearSolver::cholmod
                  : solver_name == "cg"    ? qrl::LinearSolver::cg
                                           : qrl::LinearSolver::automatic;
  auto progress = [&](const std::string& line) {
    if (!quiet) std::cerr << "qrl-stiffness: " << line << std::endl;
  };
  CrossCheck check;
  check.method = method;
  for (const char* flag : {"--strain", "--tol", "--max-steps", "--load-cases", "--history"})
    if (method == "static" && app.count(flag) > 0)
      throw qrl::InvalidInput(std::string(flag) + " applies to --method dynamic or nonlinear only");
  if (method == "nonlinear" && app.count("--history") > 0)
    throw qrl::InvalidInput("--history applies to --method dynamic only");
  if (method != "static" && app.count("--components") > 0)
    throw qrl::InvalidInput("--components applies to --method static only; use --load-cases");
  const auto cases = load_cases == "all" ? qrl::LoadCases::all : qrl::LoadCases::paper;
  check.dynamic.strain = check.nonlinear.strain = strain;
  check.dynamic.load_cases = check.nonlinear.load_cases = cases;
  check.dynamic.tolerance = tol;
  if (app.count("--tol") > 0) check.nonlinear.gradient_tolerance = tol;
  check.nonlinear.accept_tolerance = std::max(check.nonlinear.accept_tolerance,
                                              check.nonlinear.gradient_tolerance);
  check.dynamic.max_steps = max_steps;
  check.nonlinear.max_iterations = max_steps;
  check.dynamic.mass = mass;
  check.dynamic.record_history = !history_file.empty();
  if (!quiet) check.dynamic.progress = check.nonlinear.progress = progress;

  qrl::EnsembleResult result;
  qrl::Network first;
  nlohmann::json parameters;
  if (!network_file.empty()) {
    const auto given = numbers.given_generator_options();
    if (!given.empty())
      throw qrl::InvalidInput("--network conflicts with " + given +
                              ": a network read from a file is one realization, its springs are "
                              "those in the file");
    progress("reading " + network_file);
    first = qrl::internal::read_network_to_solve(network_file);
    qrl::internal::require_memory(qrl::internal::network_memory_case(first, method, solver, threads),
                                  "network '" + network_file + "'");
    progress(fmt::format("{} particles, {} bonds, {} angle springs; solving", first.particle_count(),
                         first.bonds().size(), first.angles().size()));
    if (method == "static") {
      result = qrl::run_single(first, solver);
    } else {
      // A network from a file: c_L = its median bond stiffness, d_min/d from its stiffest bond
      // (qrl/cross_checks.hpp).
      const auto t = std::chrono::steady_clock::now();
      result.realizations.push_back(cross_check_one(first, 0, check));
      qrl::summarize(result);
      result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    }
    parameters = {{"network", network_file}};
  } else {
    qrl::internal::settle_default_lmin(lattice, app.count("--lmin") > 0, lattice.a_cut, lattice.c_phi0 != 0);
    qrl::validate(lattice);
    qrl::internal::require_memory(
        qrl::internal::lattice_memory_case(lattice, method, solver, realizations, threads),
        "N = " + std::to_string(lattice.cells));
    if (!write_network.empty() || !write_lammps.empty() || !write_xyz.empty() || !write_vtk.empty())
      first = qrl::make_quasi_random_network(lattice, 0);
    qrl::EnsembleOptions options;
    options.lattice = lattice;
    options.realizations = realizations;
    options.solver = solver;
    options.threads = threads;
    options.progress = progress;
    progress(fmt::format("{} realization(s) of N = {} ({} particles each)", realizations,
                         lattice.cells, 4L * lattice.cells * lattice.cells * lattice.cells));
    if (method == "static") {
      result = qrl::run_ensemble(options);
    } else {
      // The paper's scales of the generated lattice: c_L and d_min/d = 1 − k_dev.
      check.dynamic.bond_stiffness = lattice.c_L;
      check.dynamic.dmin_over_d = 1.0 - lattice.kdev;
      const auto t0 = std::chrono::steady_clock::now();
      for (int r = 0; r < realizations; ++r) {
        auto t = std::chrono::steady_clock::now();
        const auto sites = qrl::quasi_random_sites(lattice, r);
        const double generate = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
        t = std::chrono::steady_clock::now();
        const qrl::Network network = qrl::connect_springs(qrl::lattice_box(lattice), sites,
                                                          qrl::spring_rules(lattice));
        const double springs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
        try {
          result.realizations.push_back(cross_check_one(network, r, check));
        } catch (const qrl::SolverFailure& e) {
          throw qrl::SolverFailure("realization " + std::to_string(r) + ": " + e.what());
        } catch (const qrl::UnstableLattice& e) {
          throw qrl::UnstableLattice("realization " + std::to_string(r) + ": " + e.what());
        }
        result.realizations.back().generate_seconds = generate;
        result.realizations.back().springs_seconds = springs;
        progress(fmt::format("realization {} done ({}/{})", r, r + 1, realizations));
      }
      qrl::summarize(result);
      result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    parameters = {{"cells", lattice.cells}, {"kdev", lattice.kdev},   {"acut", lattice.a_cut},
                  {"cL", lattice.c_L},      {"d", lattice.d},         {"cphi0", lattice.c_phi0},
                  {"lmin", lattice.L_min},  {"seed", lattice.seed},   {"realizations", realizations}};
  }
  parameters["mass"] = mass;
  parameters["components"] = components;
  parameters["solver"] = solver_name;
  parameters["cg_tol"] = solver.cg_tolerance;
  if (method == "dynamic") {
    parameters["strain"] = strain;
    parameters["load_cases"] = load_cases;
    parameters["tol"] = check.dynamic.tolerance;
    parameters["window_steps"] = check.dynamic.window;
    parameters["max_steps"] = check.dynamic.max_steps;
    parameters["friction_factor"] = check.dynamic.friction_factor;
    parameters["time_step_factor"] = check.dynamic.time_step_factor;
    parameters["time_step"] = check.time_step;
    parameters["friction"] = check.friction;
  } else if (method == "nonlinear") {
    parameters["strain"] = strain;
    parameters["load_cases"] = load_cases;
    parameters["tol"] = check.nonlinear.gradient_tolerance;
    parameters["accept_tol"] = check.nonlinear.accept_tolerance;
    parameters["max_steps"] = check.nonlinear.max_iterations;
  }

  qrl::internal::print_ensemble(std::cout, result);
  const auto& r0 = result.realizations.front();
  double gen = 0, springs = 0, assemble = 0, factorize = 0, solve = 0;
  for (const auto& r : result.realizations) {
    gen += r.generate_seconds;
    springs += r.springs_seconds;
    assemble += r.stiffness.timings.assemble;
    factorize += r.stiffness.timings.analyse + r.stiffness.timings.factorize;
    solve += r.stiffness.timings.solve;
  }
  std::cout << fmt::format("Counts (realization 0): {} particles, {} bonds, {} angle springs\n",
                           r0.particles, r0.bonds, r0.angles);
  std::cout << fmt::format("Timings (s, summed over realizations): generate {:.3f}, springs {:.3f}, "
                           "assemble {:.3f}, analyse+factorize {:.3f}, solve {:.3f}; wall {:.3f}\n",
                           gen, springs, assemble, factorize, solve, result.wall_seconds);

  if (method != "static")
    std::cout << fmt::format("Method: {}{}; {} {} (realization 0); diagnostics 'residual' here is the largest "
                             "final {}\n",
                             check.description,
                             method == "dynamic" ? fmt::format(", dt {:.6g}, friction {:.6g}",
                                                               check.time_step, check.friction)
                                                 : "",
                             r0.stiffness.diagnostics.iterations,
                             method == "dynamic" ? "steps" : "iterations",
                             method == "dynamic" ? "relative stress change over the last window"
                                                 : "residual force relative to the initial one");
  if (!history_file.empty())
    qrl::internal::write_file_atomically(history_file, [&](std::ostream& out) { write_history(out, check); });
  if (!json_file.empty()) {
    const auto json = qrl::internal::ensemble_json(
        parameters, method == "static" ? method : check.description, result);
    qrl::internal::write_file_atomically(json_file, [&](std::ostream& out) { out << json.dump(2) << "\n"; });
  }
  if (!write_network.empty())
    qrl::internal::write_file_atomically(write_network, [&](std::ostream& out) { qrl::write_network(out, first); });
  if (!write_lammps.empty())
    qrl::internal::write_file_atomically(write_lammps, [&](std::ostream& out) { qrl::internal::write_lammps_data(out, first, mass); });
  if (!write_xyz.empty())
    qrl::internal::write_file_atomically(write_xyz, [&](std::ostream& out) { qrl::internal::write_extended_xyz(out, first); });
  if (!write_vtk.empty())
    qrl::internal::write_file_atomically(write_vtk, [&](std::ostream& out) { qrl::internal::write_vtk(out, first); });
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-stiffness", run, argc, argv); }
