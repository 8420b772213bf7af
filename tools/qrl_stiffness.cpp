// qrl-stiffness: the effective elastic stiffness of a quasi-random lattice (or of any periodic
// spring network read from a file). A thin layer: parse and validate options, call the library,
// print and write the results. Exit codes: 0 done, 2 invalid input, 3 unstable or floppy
// lattice, 4 a solver did not converge, 1 any other failure (e.g. an output file not writable).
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
#include "app/stiffness_options.hpp"
#include "app/table.hpp"
#include "app/tool_main.hpp"
#include "io/network_file.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"
#include "qrl/export.hpp"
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
  qrl::internal::StiffnessCommandLine cli;  // the option table, shared with the fuzz target
  if (const auto stop = qrl::internal::parse_command_line(cli.app, argc, argv, "qrl-stiffness",
                                                          qrl::internal::kSeeHelpRanges))
    return *stop;
  cli.check_files();

  cli.numbers.convert();  // throws qrl::InvalidInput naming the option and its range
  if (cli.threads > 0) qrl::limit_solver_threads(cli.threads);
  cli.solver.components = cli.components == "cubic" ? qrl::Components::cubic : qrl::Components::all;
  cli.solver.solver = cli.solver_name == "cholmod" ? qrl::LinearSolver::cholmod
                      : cli.solver_name == "cg"    ? qrl::LinearSolver::cg
                                                   : qrl::LinearSolver::automatic;
  auto progress = [&](const std::string& line) {
    if (!cli.quiet) std::cerr << "qrl-stiffness: " << line << std::endl;
  };
  CrossCheck check;
  check.method = cli.method;
  for (const char* flag : {"--strain", "--tol", "--max-steps", "--load-cases", "--history"})
    if (cli.method == "static" && cli.app.count(flag) > 0)
      throw qrl::InvalidInput(std::string(flag) + " applies to --method dynamic or nonlinear only");
  if (cli.method == "nonlinear" && cli.app.count("--history") > 0)
    throw qrl::InvalidInput("--history applies to --method dynamic only");
  if (cli.method != "static" && cli.app.count("--components") > 0)
    throw qrl::InvalidInput("--components applies to --method static only; use --load-cases");
  const auto cases = cli.load_cases == "all" ? qrl::LoadCases::all : qrl::LoadCases::paper;
  check.dynamic.strain = check.nonlinear.strain = cli.strain;
  check.dynamic.load_cases = check.nonlinear.load_cases = cases;
  check.dynamic.tolerance = cli.tol;
  if (cli.app.count("--tol") > 0) check.nonlinear.gradient_tolerance = cli.tol;
  check.nonlinear.accept_tolerance = std::max(check.nonlinear.accept_tolerance,
                                              check.nonlinear.gradient_tolerance);
  check.dynamic.max_steps = cli.max_steps;
  check.nonlinear.max_iterations = cli.max_steps;
  check.dynamic.mass = cli.mass;
  check.dynamic.record_history = !cli.history_file.empty();
  if (!cli.quiet) check.dynamic.progress = check.nonlinear.progress = progress;

  qrl::EnsembleResult result;
  qrl::Network first;
  nlohmann::json parameters;
  if (!cli.network_file.empty()) {
    const auto given = cli.numbers.given_generator_options();
    if (!given.empty())
      throw qrl::InvalidInput("--network conflicts with " + given +
                              ": a network read from a file is one realization, its springs are "
                              "those in the file");
    progress("reading " + cli.network_file);
    first = qrl::internal::read_network_to_solve(cli.network_file);
    qrl::internal::require_memory(qrl::internal::network_memory_case(first, cli.method, cli.solver, cli.threads),
                                  "network '" + cli.network_file + "'");
    progress(fmt::format("{} particles, {} bonds, {} angle springs; solving", first.particle_count(),
                         first.bonds().size(), first.angles().size()));
    if (cli.method == "static") {
      result = qrl::run_single(first, cli.solver);
    } else {
      // A network from a file: c_L = its median bond stiffness, d_min/d from its stiffest bond
      // (qrl/cross_checks.hpp).
      const auto t = std::chrono::steady_clock::now();
      result.realizations.push_back(cross_check_one(first, 0, check));
      qrl::summarize(result);
      result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    }
    parameters = {{"network", cli.network_file}};
  } else {
    qrl::internal::settle_default_lmin(cli.lattice, cli.app.count("--lmin") > 0, cli.lattice.a_cut, cli.lattice.c_phi0 != 0);
    qrl::validate(cli.lattice);
    qrl::internal::require_memory(
        qrl::internal::lattice_memory_case(cli.lattice, cli.method, cli.solver, cli.realizations, cli.threads),
        "N = " + std::to_string(cli.lattice.cells));
    if (!cli.write_network.empty() || !cli.write_lammps.empty() || !cli.write_xyz.empty() || !cli.write_vtk.empty())
      first = qrl::make_quasi_random_network(cli.lattice, 0);
    qrl::EnsembleOptions options;
    options.lattice = cli.lattice;
    options.realizations = cli.realizations;
    options.solver = cli.solver;
    options.threads = cli.threads;
    options.progress = progress;
    progress(fmt::format("{} realization(s) of N = {} ({} particles each)", cli.realizations,
                         cli.lattice.cells, 4L * cli.lattice.cells * cli.lattice.cells * cli.lattice.cells));
    if (cli.method == "static") {
      result = qrl::run_ensemble(options);
    } else {
      // The paper's scales of the generated lattice: c_L and d_min/d = 1 − k_dev.
      check.dynamic.bond_stiffness = cli.lattice.c_L;
      check.dynamic.dmin_over_d = 1.0 - cli.lattice.kdev;
      const auto t0 = std::chrono::steady_clock::now();
      for (int r = 0; r < cli.realizations; ++r) {
        auto t = std::chrono::steady_clock::now();
        const auto sites = qrl::quasi_random_sites(cli.lattice, r);
        const double generate = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
        t = std::chrono::steady_clock::now();
        const qrl::Network network = qrl::connect_springs(qrl::lattice_box(cli.lattice), sites,
                                                          qrl::spring_rules(cli.lattice));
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
        progress(fmt::format("realization {} done ({}/{})", r, r + 1, cli.realizations));
      }
      qrl::summarize(result);
      result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    parameters = {{"cells", cli.lattice.cells}, {"kdev", cli.lattice.kdev},   {"acut", cli.lattice.a_cut},
                  {"cL", cli.lattice.c_L},      {"d", cli.lattice.d},         {"cphi0", cli.lattice.c_phi0},
                  {"lmin", cli.lattice.L_min},  {"seed", cli.lattice.seed},   {"realizations", cli.realizations}};
  }
  parameters["mass"] = cli.mass;
  parameters["components"] = cli.components;
  parameters["solver"] = cli.solver_name;
  parameters["cg_tol"] = cli.solver.cg_tolerance;
  if (cli.method == "dynamic") {
    parameters["strain"] = cli.strain;
    parameters["load_cases"] = cli.load_cases;
    parameters["tol"] = check.dynamic.tolerance;
    parameters["window_steps"] = check.dynamic.window;
    parameters["max_steps"] = check.dynamic.max_steps;
    parameters["friction_factor"] = check.dynamic.friction_factor;
    parameters["time_step_factor"] = check.dynamic.time_step_factor;
    parameters["time_step"] = check.time_step;
    parameters["friction"] = check.friction;
  } else if (cli.method == "nonlinear") {
    parameters["strain"] = cli.strain;
    parameters["load_cases"] = cli.load_cases;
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

  if (cli.method != "static")
    std::cout << fmt::format("Method: {}{}; {} {} (realization 0); diagnostics 'residual' here is the largest "
                             "final {}\n",
                             check.description,
                             cli.method == "dynamic" ? fmt::format(", dt {:.6g}, friction {:.6g}",
                                                               check.time_step, check.friction)
                                                 : "",
                             r0.stiffness.diagnostics.iterations,
                             cli.method == "dynamic" ? "steps" : "iterations",
                             cli.method == "dynamic" ? "relative stress change over the last window"
                                                 : "residual force relative to the initial one");
  if (!cli.history_file.empty())
    qrl::internal::write_file_atomically(cli.history_file, [&](std::ostream& out) { write_history(out, check); });
  if (!cli.json_file.empty()) {
    const auto json = qrl::internal::ensemble_json(
        parameters, cli.method == "static" ? cli.method : check.description, result);
    qrl::internal::write_file_atomically(cli.json_file, [&](std::ostream& out) { out << json.dump(2) << "\n"; });
  }
  if (!cli.write_network.empty())
    qrl::internal::write_file_atomically(cli.write_network, [&](std::ostream& out) { qrl::write_network(out, first); });
  if (!cli.write_lammps.empty())
    qrl::internal::write_file_atomically(cli.write_lammps, [&](std::ostream& out) { qrl::write_lammps_data(out, first, cli.mass); });
  if (!cli.write_xyz.empty())
    qrl::internal::write_file_atomically(cli.write_xyz, [&](std::ostream& out) { qrl::write_extended_xyz(out, first); });
  if (!cli.write_vtk.empty())
    qrl::internal::write_file_atomically(cli.write_vtk, [&](std::ostream& out) { qrl::write_vtk(out, first); });
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-stiffness", run, argc, argv); }
