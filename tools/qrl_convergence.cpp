// qrl-convergence: error against run time for one lattice, for every route to C11, C12, C44
// (issue 4 §4): static CHOLMOD (or CG) as the reference, static CG per tolerance and
// preconditioner, dynamic relaxation sampled at checkpoints, nonlinear (Ceres); a CSV row per
// (method, setting) and a log-log PNG of the maximum error against wall time (--from-csv redraws
// it from an earlier CSV without computing anything). The method, what is timed and how the
// thresholds are read: src/studies/convergence_study.hpp; the CSV: src/app/convergence_table.hpp.
//
//   OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 qrl-convergence --cells 8
//       --csv data/convergence_N8.csv --png data/convergence_N8.png
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "app/atomic_file.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
#include "qrl_convergence/convergence_plot.hpp"
#include "qrl_convergence/convergence_table.hpp"
#include "app/option_groups.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/tool_main.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "studies/convergence_study.hpp"

namespace {

// --cg-preconditioners names, as qrl::from_string(…, CgPreconditioner*) reads them.
qrl::CgPreconditioner parse_preconditioner(const std::string& name) {
  qrl::CgPreconditioner value{};
  if (!qrl::from_string(name, &value))
    throw qrl::InvalidInput("--cg-preconditioners: '" + name +
                            "' is not a preconditioner: allowed are two-level, block-jacobi, jacobi");
  return value;
}

// A comma-separated list of numbers, each in the range `ok` (range: its text; what: the text of
// a refusal as not a number); empty items are skipped when skip_empty, else refused.
template <class Ok>
std::vector<double> parse_list(const std::string& flag, const std::string& text, const std::string& what,
                               const std::string& range, Ok ok, bool skip_empty) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (skip_empty && item.empty()) continue;
    const double v = qrl::internal::parse_real(flag, item, what);
    if (!ok(v)) throw qrl::InvalidInput(flag + ": " + item + " is out of range: allowed is " + range);
    out.push_back(v);
  }
  return out;
}

// What the command line gives.
struct Command {
  qrl::QrlParameters p;
  qrl::internal::NumberOptions numbers;
  std::string reference = "cholmod", cg_list = "1e-2,1e-3,1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10,1e-11,1e-12";
  std::string csv, png, from_csv;
  std::string preconditioner_list = qrl::to_string(qrl::StaticOptions{}.cg_preconditioner);
  double strain = 1e-4, dyn_tol = 1e-9, reference_cg_tol = 1e-13;
  std::string small_strains = "1e-6,1e-7";
  int interval = 100, max_steps = 400000;
  bool no_nonlinear = false, no_dynamic = false, quiet = false;
};

void add_options(CLI::App& app, Command& c) {
  auto& numbers = c.numbers;
  c.p.cells = 8;
  c.p.kdev = 0.67;
  qrl::internal::add_lattice_size_options(app, numbers, c.p);
  qrl::internal::add_cphi0_option(app, numbers, c.p);
  qrl::internal::add_lmin_option(app, numbers, c.p);
  numbers.add_uint64(app, "--seed", c.p.seed, "random seed (realization 0 is used)", true);
  app.add_option("--reference", c.reference,
                 "cholmod: CHOLMOD is the reference; cg: CG at --reference-cg-tol (when CHOLMOD is "
                 "too costly)")
      ->check(CLI::IsMember({"cholmod", "cg"}))
      ->capture_default_str();
  numbers.add_real(app, "--reference-cg-tol", c.reference_cg_tol, "CG tolerance of the cg reference", "0 < tol < 1", [](double v) { return v > 0 && v < 1; }, false);
  app.add_option("--cg-tols", c.cg_list, "comma-separated CG tolerances")->capture_default_str();
  app.add_option("--cg-preconditioners", c.preconditioner_list,
                 "comma-separated CG preconditioners, one CG series each (the first also for the "
                 "cg reference); as StaticOptions::cg_preconditioner where this qrl has it")
      ->capture_default_str();
  numbers.add_real(app, "--strain", c.strain, "dynamic (central and one-sided) strain eps", "0 < strain <= 0.1", [](double v) { return v > 0 && v <= 0.1; }, false);
  app.add_option("--small-strains", c.small_strains,
                 "comma-separated strains of extra one-sided dynamic calls (empty: none)")
      ->capture_default_str();
  numbers.add_real(app, "--dynamic-tol", c.dyn_tol, "dynamic stopping tolerance (relative stress change over 1000 steps)", "0 < tol < 1", [](double v) { return v > 0 && v < 1; }, false);
  numbers.add_int(app, "--checkpoint-interval", c.interval, "dynamic: steps between samples", 1, 1000000, false);
  numbers.add_int(app, "--max-steps", c.max_steps, "dynamic: step limit per run", 1000, 1000000000, false);
  app.add_flag("--no-nonlinear", c.no_nonlinear, "skip the nonlinear (Ceres) route");
  app.add_flag("--no-dynamic", c.no_dynamic, "skip the dynamic routes");
  app.add_option("--csv", c.csv, "write the rows as CSV to FILE (required unless --from-csv)");
  app.add_option("--from-csv", c.from_csv, "redraw --png from the CSV of an earlier run (nothing is computed)");
  app.add_option("--png", c.png, "write the log-log plot as PNG to FILE (gnuplot)");
  app.add_flag("-q,--quiet", c.quiet, "no progress on stderr");
}

// The study's options from the command line, checked before any work.
qrl::internal::ConvergenceOptions study_options(const Command& c) {
  qrl::internal::ConvergenceOptions study;
  study.lattice = c.p;
  study.reference = c.reference == "cholmod" ? qrl::internal::ConvergenceReference::cholmod
                                             : qrl::internal::ConvergenceReference::cg;
  study.reference_cg_tolerance = c.reference_cg_tol;
  study.cg_tolerances = parse_list("--cg-tols", c.cg_list, "comma-separated numbers in (0, 1)",
                                   "(0, 1)", [](double v) { return v > 0 && v < 1; }, false);
  if (study.cg_tolerances.empty()) throw qrl::InvalidInput("--cg-tols is empty: give at least one tolerance");
  std::stringstream in(c.preconditioner_list);
  for (std::string item; std::getline(in, item, ',');) study.preconditioners.push_back(parse_preconditioner(item));
  if (study.preconditioners.empty()) throw qrl::InvalidInput("--cg-preconditioners is empty");
  qrl::validate(c.p);
  qrl::StaticOptions sizing;  // the reference dominates: CHOLMOD, or CG
  sizing.solver = c.reference == "cholmod" ? qrl::LinearSolver::cholmod : qrl::LinearSolver::cg;
  qrl::internal::require_memory(
      qrl::internal::lattice_memory_case(c.p, qrl::StiffnessMethod::static_response, sizing, 1, 0),
      "N = " + std::to_string(c.p.cells));
  study.dynamic = !c.no_dynamic;
  study.strain = c.strain;
  // Parsed before any work (a bad strain was once refused only after the static runs), and only
  // with the dynamic routes, which alone use it.
  if (study.dynamic)
    study.small_strains = parse_list("--small-strains", c.small_strains, "0 < strain <= 0.1",
                                     "0 < strain <= 0.1", [](double v) { return v > 0 && v <= 0.1; }, true);
  study.dynamic_tolerance = c.dyn_tol;
  study.checkpoint_interval = c.interval;
  study.max_steps = c.max_steps;
  study.nonlinear = !c.no_nonlinear;
  return study;
}

int run(int argc, char** argv) {
  Command c;
  CLI::App app{"qrl-convergence: error against wall time of the static (CHOLMOD, CG), dynamic and "
               "nonlinear routes to C11, C12, C44 of one lattice (realization 0), as CSV and a "
               "log-log PNG"};
  app.set_help_flag("-h,--help", "Print this help and exit");
  add_options(app, c);
  if (const auto stop = qrl::internal::parse_and_check(app, argc, argv, "qrl-convergence", qrl::internal::kSeeHelp,
                                                       {"--from-csv"}, {"--csv", "--png"}, c.numbers))
    return *stop;
  qrl::internal::settle_default_lmin(c.p, app.count("--lmin") > 0, c.p.a_cut, c.p.c_phi0 != 0);
  if (!c.from_csv.empty()) {
    if (c.png.empty()) throw qrl::InvalidInput("--from-csv needs --png");
    qrl::internal::replot_convergence_csv(c.from_csv, c.png);
    return 0;
  }
  if (c.csv.empty()) throw qrl::InvalidInput("--csv FILE is required");
  qrl::internal::ConvergenceOptions study = study_options(c);
  auto progress = [](const std::string& line) { std::cerr << "qrl-convergence: " << line << std::endl; };
  if (!c.quiet) study.progress = progress;
  const char* omp = std::getenv("OMP_NUM_THREADS");
  if (!c.quiet && (omp == nullptr || std::string(omp) != "1"))
    progress("note: OMP_NUM_THREADS is not 1, so CG may use several threads while dynamic "
             "relaxation uses one");

  const qrl::internal::ConvergenceStudy result = qrl::internal::run_convergence_study(study);
  const std::string summary = qrl::internal::convergence_summary_text(result, qrl::internal::summarize(result));
  std::cout << summary;
  qrl::internal::write_file_atomically(c.csv, [&](std::ostream& out) {
    qrl::internal::write_convergence_csv(out, result, c.preconditioner_list, summary);
  });
  if (!c.quiet) progress("wrote " + c.csv);
  if (!c.png.empty()) {
    qrl::internal::plot_convergence_png(c.png, result);
    if (!c.quiet) progress("wrote " + c.png);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-convergence", run, argc, argv); }
