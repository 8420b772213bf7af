// qrl-stiffness: the effective elastic stiffness of a quasi-random lattice (or of any periodic
// spring network read from a file). A thin layer: parse and validate options, call the library,
// print and write the results. Exit codes: 0 done, 2 invalid input, 3 unstable or floppy
// lattice, 4 a solver did not converge, 1 any other failure (e.g. an output file not writable).
#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <iostream>
#include <string>

#include "app/atomic_file.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
#include "app/json_report.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/stiffness_options.hpp"
#include "app/table.hpp"
#include "app/tool_main.hpp"
#include "studies/dynamic_history_csv.hpp"
#include "io/network_file.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"
#include "qrl/export.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network_io.hpp"
#include "studies/cross_check.hpp"

namespace {

using Progress = std::function<void(const std::string&)>;

// The cross-check's settings (--method dynamic|nonlinear; studies/cross_check.hpp).
qrl::internal::CrossCheck cross_check_of(const qrl::internal::StiffnessCommandLine& cli, const Progress& progress) {
  qrl::internal::CrossCheck check;
  check.method = cli.method;
  qrl::LoadCases cases = qrl::LoadCases::paper;
  qrl::from_string(cli.load_cases, &cases);  // --load-cases's names are the library's (IsMember checked them)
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
  return check;
}

// --method's names are the library's (IsMember checked them).
qrl::StiffnessMethod method_of(const qrl::internal::StiffnessCommandLine& cli) {
  qrl::StiffnessMethod method = qrl::StiffnessMethod::static_response;
  qrl::from_string(cli.method, &method);
  return method;
}

// Solves the network of --network, or the ensemble of the lattice; *first is the network the
// exports write (read, or realization 0 when an export is asked for), *parameters the JSON's.
qrl::EnsembleResult solve(const qrl::internal::StiffnessCommandLine& cli, qrl::internal::CrossCheck& check,
                          const Progress& progress, qrl::Network* first, nlohmann::json* parameters) {
  if (!cli.network_file.empty()) {
    progress("reading " + cli.network_file);
    *first = qrl::internal::read_network_to_solve(cli.network_file);
    qrl::internal::require_memory(qrl::internal::network_memory_case(*first, method_of(cli), cli.solver, cli.threads),
                                  "network '" + cli.network_file + "'");
    progress(fmt::format("{} particles, {} bonds, {} angle springs; solving", first->particle_count(),
                         first->bonds().size(), first->angles().size()));
    *parameters = {{"network", cli.network_file}};
    return cli.method == "static" ? qrl::run_single(*first, cli.solver)
                                  : qrl::internal::cross_check_network(*first, check);
  }
  qrl::internal::require_memory(
      qrl::internal::lattice_memory_case(cli.lattice, method_of(cli), cli.solver, cli.realizations, cli.threads),
      "N = " + std::to_string(cli.lattice.cells));
  if (!cli.write_network.empty() || !cli.write_lammps.empty() || !cli.write_xyz.empty() || !cli.write_vtk.empty())
    *first = qrl::make_quasi_random_network(cli.lattice, 0);
  qrl::EnsembleOptions options;
  options.lattice = cli.lattice;
  options.realizations = cli.realizations;
  options.solver = cli.solver;
  options.threads = cli.threads;
  options.progress = progress;
  progress(fmt::format("{} realization(s) of N = {} ({} particles each)", cli.realizations,
                       cli.lattice.cells, 4L * cli.lattice.cells * cli.lattice.cells * cli.lattice.cells));
  *parameters = {{"cells", cli.lattice.cells}, {"kdev", cli.lattice.kdev},   {"acut", cli.lattice.a_cut},
                 {"cL", cli.lattice.c_L},      {"d", cli.lattice.d},         {"cphi0", cli.lattice.c_phi0},
                 {"lmin", cli.lattice.L_min},  {"seed", cli.lattice.seed},   {"realizations", cli.realizations}};
  return cli.method == "static" ? qrl::run_ensemble(options)
                                : qrl::internal::cross_check_ensemble(cli.lattice, cli.realizations, check, progress);
}

// The JSON's parameters of the method, besides the lattice's.
void add_method_parameters(const qrl::internal::StiffnessCommandLine& cli, const qrl::internal::CrossCheck& check,
                           nlohmann::json& parameters) {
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

}

// The report after the ensemble's table: counts, timings and, for a cross-check, its method.
void print_report(const qrl::internal::StiffnessCommandLine& cli, const qrl::internal::CrossCheck& check,
                  const qrl::EnsembleResult& result) {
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
                             "final {}{}\n",
                             check.description,
                             cli.method == "dynamic" ? fmt::format(", dt {:.6g}, friction {:.6g}",
                                                               check.time_step, check.friction)
                                                 : "",
                             r0.stiffness.diagnostics.iterations,
                             cli.method == "dynamic" ? "steps" : "iterations",
                             cli.method == "dynamic" ? "relative stress change over the last window"
                                                 : "residual force relative to the initial one",
                             cli.method == "dynamic" ? "; no error estimate (error_estimate, solver_error and "
                                                       "rounding_error are null)"
                                                 : "");
}

void write_outputs(const qrl::internal::StiffnessCommandLine& cli, const qrl::internal::CrossCheck& check,
                   const qrl::EnsembleResult& result, const qrl::Network& first, const nlohmann::json& parameters) {
  if (!cli.history_file.empty())
    qrl::internal::write_file_atomically(cli.history_file, [&](std::ostream& out) { qrl::internal::write_dynamic_history_csv(out, check); });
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
}

int run(int argc, char** argv) {
  qrl::internal::StiffnessCommandLine cli;  // the option table, shared with the fuzz target
  if (const auto stop = qrl::internal::parse_command_line(cli.app, argc, argv, "qrl-stiffness",
                                                          qrl::internal::kSeeHelpRanges))
    return *stop;
  cli.check_options();  // throws qrl::InvalidInput naming the option and what is allowed
  if (cli.threads > 0) qrl::limit_solver_threads(cli.threads);
  qrl::from_string(cli.components, &cli.solver.components);  // names checked by CLI11
  qrl::from_string(cli.solver_name, &cli.solver.solver);
  const Progress progress = [&](const std::string& line) {
    if (!cli.quiet) std::cerr << "qrl-stiffness: " << line << std::endl;
  };
  qrl::internal::CrossCheck check = cross_check_of(cli, progress);
  qrl::Network first;
  nlohmann::json parameters;
  const qrl::EnsembleResult result = solve(cli, check, progress, &first, &parameters);
  add_method_parameters(cli, check, parameters);
  print_report(cli, check, result);
  write_outputs(cli, check, result, first, parameters);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-stiffness", run, argc, argv); }
