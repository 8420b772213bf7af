// qrl-sweep: one lattice parameter (kdev, cphi0, lmin or acut) over a range of values, an
// ensemble of realizations at each point; CSV of the moduli (mean and standard error), a PNG plot
// with error bars (gnuplot), and where a quantity crosses a level. A point whose lattice is
// unstable is recorded as such and the sweep goes on. A thin layer over qrl/sweep.hpp.
// Exit codes: 0 done (unstable points included), 2 invalid input, 3 no value gives a stable lattice
// (4 when every value's solver failed; the CSV is still written), 1 any other failure.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "app/atomic_file.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
#include "app/option_groups.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "qrl_sweep/sweep_plot.hpp"
#include "qrl_sweep/sweep_report.hpp"
#include "app/tool_main.hpp"
#include "studies/sweep_csv.hpp"
#include "qrl/error.hpp"
#include "qrl/sweep.hpp"
#include "common/text.hpp"

namespace {

// What the command line gives.
struct Command {
  qrl::QrlParameters lattice;
  qrl::StaticOptions solver;
  qrl::internal::NumberOptions numbers;
  std::string param, range, values_text, csv_file, realizations_csv, plot_file, replot;
  std::string components = "all", solver_name = "auto";
  std::string plot_x = "value", plot_y, plot_y2, title, plot_xrange, plot_yrange;
  std::vector<std::string> hlines_text, crossing_text;
  int realizations = 10, threads = 0;
  bool quiet = false, stop_on_unstable = false;
};

void add_sweep_options(CLI::App& app, Command& c) {
  app.add_option("--param", c.param, "the swept parameter: kdev, cphi0, lmin or acut")
      ->check(CLI::IsMember(qrl::names_of<qrl::SweepParameter>()));
  app.add_option("--range", c.range,
                 "START:STOP:STEP, STOP included (STEP < 0 sweeps downwards), e.g. 0:0.9:0.05");
  app.add_option("--values", c.values_text,
                 "comma-separated values, merged with --range (e.g. finer points near a crossing)");
  qrl::internal::add_lattice_options(app, c.numbers, c.lattice);
  c.numbers.add_uint64(app, "--seed", c.lattice.seed, "random seed; realization r uses (seed, r), at every value", true);
  c.numbers.add_int(app, "--realizations", c.realizations, "realizations at each value", 1, 1000000, true);
  qrl::internal::add_threads_option(app, c.numbers, c.threads);
  qrl::internal::add_cg_tol_option(app, c.numbers, c.solver);
  app.add_option("--components", c.components,
                 "all: the full 6x6 C; cubic: only the e11 and e12 columns (C11, C12, C44; about "
                 "3x faster, enough for eta and nu of a lattice cubic on average)")
      ->check(CLI::IsMember(qrl::names_of<qrl::Components>()))
      ->capture_default_str();
  qrl::internal::add_solver_option(app, c.solver_name);
  app.add_flag("--stop-on-unstable", c.stop_on_unstable,
               "stop after the first value whose lattice is unstable (or whose solver fails)");
}

void add_output_options(CLI::App& app, Command& c) {
  app.add_option("--csv", c.csv_file, "write the sweep as CSV to FILE (default: to stdout)");
  app.add_option("--realizations-csv", c.realizations_csv,
                 "write every realization's moduli and spring counts as CSV to FILE");
  app.add_option("--plot", c.plot_file, "write a PNG plot (gnuplot) to FILE");
  app.add_option("--plot-x", c.plot_x,
                 "x axis of the plot: value (the swept parameter) or a quantity, e.g. "
                 "angles_per_particle")
      ->capture_default_str();
  app.add_option("--plot-y", c.plot_y,
                 "quantity plotted: C11 C12 C44 eta nu E A_U bonds_per_particle "
                 "angles_per_particle (default: eta for kdev and acut, nu otherwise)");
  app.add_option("--plot-y2", c.plot_y2, "a second quantity on the right axis");
  app.add_option("--hline", c.hlines_text, "a horizontal reference line at this value of the y quantity (repeatable)");
  app.add_option("--title", c.title, "plot title (default: the fixed parameters)");
  app.add_option("--plot-xrange", c.plot_xrange, "x range of the plot, LO:HI (default: all points)");
  app.add_option("--plot-yrange", c.plot_yrange, "y range of the plot, LO:HI (default: automatic)");
  app.add_option("--crossing", c.crossing_text,
                 "report where the plotted quantity crosses this level (repeatable), with its "
                 "uncertainty");
  app.add_option("--replot", c.replot,
                 "read a sweep CSV written by qrl-sweep instead of computing (plot and crossings only)");
  app.add_flag("-q,--quiet", c.quiet, "no progress on stderr");
}

// --replot: the sweep from its CSV, refusing every option that would compute one.
qrl::SweepResult read_replot(const CLI::App& app, const Command& c) {
  for (const char* flag : {"--param", "--range", "--values", "--components", "--solver", "--stop-on-unstable",
                           "--csv", "--realizations-csv", "--threads", "--cg-tol"})
    if (app.count(flag) > 0)
      throw qrl::InvalidInput(std::string("--replot conflicts with ") + flag +
                              ": it only plots a sweep that was computed before");
  const auto given = c.numbers.given_generator_options();
  if (!given.empty()) throw qrl::InvalidInput("--replot conflicts with " + given);
  std::ifstream in(c.replot);
  if (!in) throw qrl::InvalidInput("--replot: cannot open '" + c.replot + "'");
  return qrl::internal::read_sweep_csv(in);
}

// The values of --range and --values, merged.
std::vector<double> sweep_values(const Command& c) {
  std::vector<double> from_range, extra;
  if (!c.range.empty()) {
    const auto parts = qrl::internal::split_list(c.range, ':');
    const std::string allowed = "START:STOP:STEP, three finite numbers";
    if (parts.size() != 3)
      throw qrl::InvalidInput("--range = '" + c.range + "' is not START:STOP:STEP: allowed is " + allowed);
    from_range = qrl::sweep_range(qrl::internal::parse_real("--range", parts[0], allowed),
                                  qrl::internal::parse_real("--range", parts[1], allowed),
                                  qrl::internal::parse_real("--range", parts[2], allowed));
  }
  if (!c.values_text.empty())
    for (const auto& t : qrl::internal::split_list(c.values_text, ','))
      extra.push_back(qrl::internal::parse_real("--values", t, "comma-separated finite numbers"));
  const auto values = qrl::merge_sweep_values(from_range, extra);
  if (values.empty()) throw qrl::InvalidInput("no values to sweep: give --range and/or --values");
  return values;
}

// The sweep's options from the command line, every point's memory checked.
qrl::SweepOptions sweep_options(const CLI::App& app, Command& c) {
  if (c.param.empty()) throw qrl::InvalidInput("--param is required: kdev, cphi0, lmin or acut");
  if (c.components == "cubic" && (c.plot_y == "A_U" || c.plot_y2 == "A_U"))
    throw qrl::InvalidInput("--plot-y/--plot-y2 A_U needs the full C: --components cubic does not measure it");
  const qrl::SweepParameter which = qrl::parse_sweep_parameter(c.param);
  if (app.count("--" + c.param) > 0)
    throw qrl::InvalidInput("--" + c.param + " conflicts with --param " + c.param +
                            ": the swept values come from --range and --values");
  const auto values = sweep_values(c);
  const qrl::SweepLatticeSpan span = qrl::sweep_lattice_span(c.lattice, which, values);
  qrl::internal::settle_default_lmin(c.lattice, app.count("--lmin") > 0 || which == qrl::SweepParameter::lmin,
                                     span.smallest_acut, span.angle_springs);
  c.solver.components = c.components == "cubic" ? qrl::Components::cubic : qrl::Components::all;
  qrl::from_string(c.solver_name, &c.solver.solver);  // auto, cholmod or cg (checked by CLI11)
  qrl::SweepOptions options;
  options.parameter = which;
  options.values = values;
  options.stop_on_unstable = c.stop_on_unstable;
  options.ensemble.lattice = c.lattice;
  options.ensemble.realizations = c.realizations;
  options.ensemble.solver = c.solver;
  options.ensemble.threads = c.threads;
  for (const double v : values)
    qrl::internal::require_memory(
        qrl::internal::lattice_memory_case(qrl::with_sweep_value(c.lattice, which, v),
                                           qrl::StiffnessMethod::static_response, c.solver,
                                           c.realizations, c.threads),
        "N = " + std::to_string(c.lattice.cells) + ", " + c.param + " = " + qrl::internal::shortest_text(v));
  return options;
}

// Runs the sweep and writes its CSVs.
qrl::SweepResult compute(const CLI::App& app, Command& c) {
  qrl::SweepOptions options = sweep_options(app, c);
  if (!c.quiet) {
    options.progress = [](const std::string& line) { std::cerr << "qrl-sweep: " << line << std::endl; };
    options.ensemble.progress = [](const std::string& line) { std::cerr << "qrl-sweep:   " << line << std::endl; };
    std::cerr << fmt::format("qrl-sweep: {} over {} values, {} realization(s) of N = {} each "
                             "({} particles), components {}, solver {}\n",
                             c.param, options.values.size(), c.realizations, c.lattice.cells,
                             4L * c.lattice.cells * c.lattice.cells * c.lattice.cells, c.components, c.solver_name);
  }
  const qrl::SweepResult result = qrl::run_sweep(options);
  if (!c.quiet) std::cerr << fmt::format("qrl-sweep: done in {:.1f} s\n", result.wall_seconds);
  if (c.csv_file.empty())
    qrl::internal::write_sweep_csv(std::cout, result);
  else
    qrl::internal::write_file_atomically(c.csv_file, [&](std::ostream& out) { qrl::internal::write_sweep_csv(out, result); });
  if (!c.realizations_csv.empty())
    qrl::internal::write_file_atomically(c.realizations_csv, [&](std::ostream& out) {
      qrl::internal::write_sweep_realizations_csv(out, result);
    });
  return result;
}

// The plot's settings from the command line.
qrl::internal::SweepPlot plot_settings(const Command& c, const std::vector<double>& hlines) {
  qrl::internal::SweepPlot plot;
  plot.x = c.plot_x;
  plot.y = c.plot_y;
  plot.y2 = c.plot_y2;
  plot.hlines = hlines;
  plot.title = c.title;
  plot.xrange = qrl::internal::plot_range("--plot-xrange", c.plot_xrange);
  plot.yrange = qrl::internal::plot_range("--plot-yrange", c.plot_yrange);
  return plot;
}

bool any_point(const qrl::SweepResult& result, qrl::PointStatus status) {
  for (const auto& p : result.points)
    if (p.status == status) return true;
  return false;
}

// Without a stable point there is no sweep to report (only the CSV saying why): exit 3, or 4 when
// every point's solver failed.
void refuse_without_stable_point(const qrl::SweepResult& result) {
  if (any_point(result, qrl::PointStatus::stable) || result.points.empty()) return;
  const std::string why = "no value of the sweep gives a stable lattice (the first: " + result.points.front().message + ")";
  if (any_point(result, qrl::PointStatus::unstable)) throw qrl::UnstableLattice(why);
  throw qrl::SolverFailure(why);
}

int run(int argc, char** argv) {
  Command c;
  CLI::App app{"qrl-sweep: the moduli of quasi-random lattices (Tsaplin & Kuzkin 2018) against one "
               "parameter, an ensemble of realizations at each value (the same seed at every "
               "value).\nWrites CSV (mean and standard error of C11, C12, C44, eta, nu, E, A_U; "
               "springs per particle; stability) and a PNG plot (gnuplot). Moduli in c_L/d."};
  app.set_help_flag("-h,--help", "Print this help and exit");
  add_sweep_options(app, c);
  add_output_options(app, c);
  if (const auto stop = qrl::internal::parse_and_check(app, argc, argv, "qrl-sweep", qrl::internal::kSeeHelpRanges,
                                                       {"--replot"}, {"--csv", "--realizations-csv", "--plot"}, c.numbers))
    return *stop;

  std::vector<double> hlines, crossings;
  for (const auto& t : c.hlines_text) hlines.push_back(qrl::internal::parse_real("--hline", t, "a finite number"));
  for (const auto& t : c.crossing_text) crossings.push_back(qrl::internal::parse_real("--crossing", t, "a finite number"));
  const qrl::SweepResult result = c.replot.empty() ? compute(app, c) : read_replot(app, c);

  const bool csv_on_stdout = c.replot.empty() && c.csv_file.empty();
  std::ostream& report = csv_on_stdout ? std::cerr : std::cout;
  if (!csv_on_stdout) qrl::internal::print_sweep_summary(report, result);
  if (c.plot_y.empty())
    c.plot_y = (result.parameter == qrl::SweepParameter::kdev || result.parameter == qrl::SweepParameter::acut) ? "eta" : "nu";
  for (double level : crossings) qrl::internal::print_sweep_crossings(report, result, c.plot_y, level);
  // A plot of spring counts is made without a stable point too.
  const bool spring_count = c.plot_y == "bonds_per_particle" || c.plot_y == "angles_per_particle";
  if (!c.plot_file.empty() && (any_point(result, qrl::PointStatus::stable) || spring_count)) {
    qrl::internal::plot_sweep_png(c.plot_file, result, plot_settings(c, hlines));
    if (!c.quiet) std::cerr << "qrl-sweep: plot written to " << c.plot_file << "\n";
  }
  refuse_without_stable_point(result);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-sweep", run, argc, argv); }
