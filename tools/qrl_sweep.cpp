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

#include "app/atomic_file.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
#include "app/option_groups.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/sweep_plot.hpp"
#include "app/sweep_report.hpp"
#include "app/tool_main.hpp"
#include "io/sweep_csv.hpp"
#include "qrl/error.hpp"
#include "qrl/sweep.hpp"
#include "common/text.hpp"

namespace {

int run(int argc, char** argv) {
  qrl::QrlParameters lattice;
  qrl::StaticOptions solver;
  qrl::internal::NumberOptions numbers;
  std::string param, range, values_text, csv_file, realizations_csv, plot_file, replot;
  std::string components = "all", solver_name = "auto";
  std::string plot_x = "value", plot_y, plot_y2, title, plot_xrange, plot_yrange;
  std::vector<std::string> hlines_text, crossing_text;
  int realizations = 10, threads = 0;
  bool quiet = false, stop_on_unstable = false;

  CLI::App app{"qrl-sweep: the moduli of quasi-random lattices (Tsaplin & Kuzkin 2018) against one "
               "parameter, an ensemble of realizations at each value (the same seed at every "
               "value).\nWrites CSV (mean and standard error of C11, C12, C44, eta, nu, E, A_U; "
               "springs per particle; stability) and a PNG plot (gnuplot). Moduli in c_L/d."};
  app.set_help_flag("-h,--help", "Print this help and exit");
  app.add_option("--param", param, "the swept parameter: kdev, cphi0, lmin or acut")
      ->check(CLI::IsMember({"kdev", "cphi0", "lmin", "acut"}));
  app.add_option("--range", range,
                 "START:STOP:STEP, STOP included (STEP < 0 sweeps downwards), e.g. 0:0.9:0.05");
  app.add_option("--values", values_text,
                 "comma-separated values, merged with --range (e.g. finer points near a crossing)");
  qrl::internal::add_lattice_size_options(app, numbers, lattice);
  qrl::internal::add_lattice_scale_options(app, numbers, lattice);
  qrl::internal::add_cphi0_option(app, numbers, lattice);
  qrl::internal::add_lmin_option(app, numbers, lattice);
  numbers.add_uint64(app, "--seed", lattice.seed, "random seed; realization r uses (seed, r), at every value", true);
  numbers.add_int(app, "--realizations", realizations, "realizations at each value",
                  1, 1000000, true);
  qrl::internal::add_threads_option(app, numbers, threads);
  qrl::internal::add_cg_tol_option(app, numbers, solver);
  app.add_option("--components", components,
                 "all: the full 6x6 C; cubic: only the e11 and e12 columns (C11, C12, C44; about "
                 "3x faster, enough for eta and nu of a lattice cubic on average)")
      ->check(CLI::IsMember({"all", "cubic"}))
      ->capture_default_str();
  qrl::internal::add_solver_option(app, solver_name);
  app.add_flag("--stop-on-unstable", stop_on_unstable,
               "stop after the first value whose lattice is unstable (or whose solver fails)");
  app.add_option("--csv", csv_file, "write the sweep as CSV to FILE (default: to stdout)");
  app.add_option("--realizations-csv", realizations_csv,
                 "write every realization's moduli and spring counts as CSV to FILE");
  app.add_option("--plot", plot_file, "write a PNG plot (gnuplot) to FILE");
  app.add_option("--plot-x", plot_x,
                 "x axis of the plot: value (the swept parameter) or a quantity, e.g. "
                 "angles_per_particle")
      ->capture_default_str();
  app.add_option("--plot-y", plot_y,
                 "quantity plotted: C11 C12 C44 eta nu E A_U bonds_per_particle "
                 "angles_per_particle (default: eta for kdev and acut, nu otherwise)");
  app.add_option("--plot-y2", plot_y2, "a second quantity on the right axis");
  app.add_option("--hline", hlines_text, "a horizontal reference line at this value of the y quantity (repeatable)");
  app.add_option("--title", title, "plot title (default: the fixed parameters)");
  app.add_option("--plot-xrange", plot_xrange, "x range of the plot, LO:HI (default: all points)");
  app.add_option("--plot-yrange", plot_yrange, "y range of the plot, LO:HI (default: automatic)");
  app.add_option("--crossing", crossing_text,
                 "report where the plotted quantity crosses this level (repeatable), with its "
                 "uncertainty");
  app.add_option("--replot", replot,
                 "read a sweep CSV written by qrl-sweep instead of computing (plot and crossings only)");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");

  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-sweep",
                                                          qrl::internal::kSeeHelpRanges))
    return *stop;
  qrl::internal::check_file_options(app, {"--replot"}, {"--csv", "--realizations-csv", "--plot"});
  numbers.convert();

  std::vector<double> hlines, crossings;
  for (const auto& t : hlines_text) hlines.push_back(qrl::internal::parse_real("--hline", t, "a finite number"));
  for (const auto& t : crossing_text)
    crossings.push_back(qrl::internal::parse_real("--crossing", t, "a finite number"));

  qrl::SweepResult result;
  if (!replot.empty()) {
    for (const char* flag : {"--param", "--range", "--values", "--components", "--solver",
                             "--stop-on-unstable", "--csv", "--realizations-csv", "--threads",
                             "--cg-tol"})
      if (app.count(flag) > 0)
        throw qrl::InvalidInput(std::string("--replot conflicts with ") + flag +
                                ": it only plots a sweep that was computed before");
    const auto given = numbers.given_generator_options();
    if (!given.empty()) throw qrl::InvalidInput("--replot conflicts with " + given);
    std::ifstream in(replot);
    if (!in) throw qrl::InvalidInput("--replot: cannot open '" + replot + "'");
    result = qrl::internal::read_sweep_csv(in);
  } else {
    if (param.empty()) throw qrl::InvalidInput("--param is required: kdev, cphi0, lmin or acut");
    if (components == "cubic" && (plot_y == "A_U" || plot_y2 == "A_U"))
      throw qrl::InvalidInput("--plot-y/--plot-y2 A_U needs the full C: --components cubic does not measure it");
    const qrl::SweepParameter which = qrl::parse_sweep_parameter(param);
    if (app.count("--" + param) > 0)
      throw qrl::InvalidInput("--" + param + " conflicts with --param " + param +
                              ": the swept values come from --range and --values");
    std::vector<double> from_range, extra;
    if (!range.empty()) {
      const auto parts = qrl::internal::split_list(range, ':');
      const std::string allowed = "START:STOP:STEP, three finite numbers";
      if (parts.size() != 3)
        throw qrl::InvalidInput("--range = '" + range + "' is not START:STOP:STEP: allowed is " + allowed);
      from_range = qrl::sweep_range(qrl::internal::parse_real("--range", parts[0], allowed),
                                    qrl::internal::parse_real("--range", parts[1], allowed),
                                    qrl::internal::parse_real("--range", parts[2], allowed));
    }
    if (!values_text.empty())
      for (const auto& t : qrl::internal::split_list(values_text, ','))
        extra.push_back(qrl::internal::parse_real("--values", t, "comma-separated finite numbers"));
    const auto values = qrl::merge_sweep_values(from_range, extra);
    if (values.empty()) throw qrl::InvalidInput("no values to sweep: give --range and/or --values");
    const qrl::SweepLatticeSpan span = qrl::sweep_lattice_span(lattice, which, values);
    qrl::internal::settle_default_lmin(lattice, app.count("--lmin") > 0 || which == qrl::SweepParameter::lmin,
                                       span.smallest_acut, span.angle_springs);

    solver.components = components == "cubic" ? qrl::Components::cubic : qrl::Components::all;
    qrl::from_string(solver_name, &solver.solver);  // auto, cholmod or cg (checked by CLI11)
    qrl::SweepOptions options;
    options.parameter = which;
    options.values = values;
    options.stop_on_unstable = stop_on_unstable;
    options.ensemble.lattice = lattice;
    options.ensemble.realizations = realizations;
    options.ensemble.solver = solver;
    options.ensemble.threads = threads;
    for (const double v : values)
      qrl::internal::require_memory(
          qrl::internal::lattice_memory_case(qrl::with_sweep_value(lattice, which, v), "static",
                                             solver, realizations, threads),
          "N = " + std::to_string(lattice.cells) + ", " + param + " = " + qrl::internal::shortest_text(v));
    if (!quiet) {
      options.progress = [](const std::string& line) { std::cerr << "qrl-sweep: " << line << std::endl; };
      options.ensemble.progress = [](const std::string& line) { std::cerr << "qrl-sweep:   " << line << std::endl; };
      std::cerr << fmt::format("qrl-sweep: {} over {} values, {} realization(s) of N = {} each "
                               "({} particles), components {}, solver {}\n",
                               param, values.size(), realizations, lattice.cells,
                               4L * lattice.cells * lattice.cells * lattice.cells, components,
                               solver_name);
    }
    result = qrl::run_sweep(options);
    if (!quiet) std::cerr << fmt::format("qrl-sweep: done in {:.1f} s\n", result.wall_seconds);

    if (csv_file.empty())
      qrl::internal::write_sweep_csv(std::cout, result);
    else
      qrl::internal::write_file_atomically(csv_file, [&](std::ostream& out) { qrl::internal::write_sweep_csv(out, result); });
    if (!realizations_csv.empty())
      qrl::internal::write_file_atomically(realizations_csv, [&](std::ostream& out) {
        qrl::internal::write_sweep_realizations_csv(out, result);
      });
  }

  const bool csv_on_stdout = replot.empty() && csv_file.empty();
  std::ostream& report = csv_on_stdout ? std::cerr : std::cout;
  if (!csv_on_stdout) qrl::internal::print_sweep_summary(report, result);
  if (plot_y.empty())
    plot_y = (result.parameter == qrl::SweepParameter::kdev || result.parameter == qrl::SweepParameter::acut) ? "eta" : "nu";
  for (double level : crossings) qrl::internal::print_sweep_crossings(report, result, plot_y, level);
  // Without a stable point there is no sweep to report (only the CSV saying why, written above):
  // exit 3, or 4 when every point's solver failed; a plot of spring counts is still made.
  const qrl::SweepPoint* first_stable = nullptr;
  for (const auto& p : result.points)
    if (p.status == qrl::PointStatus::stable && !first_stable) first_stable = &p;
  const bool spring_count = plot_y == "bonds_per_particle" || plot_y == "angles_per_particle";
  if (!plot_file.empty() && (first_stable || spring_count)) {
    qrl::internal::SweepPlot plot;
    plot.x = plot_x;
    plot.y = plot_y;
    plot.y2 = plot_y2;
    plot.hlines = hlines;
    plot.title = title;
    for (const auto* r : {&plot_xrange, &plot_yrange}) {
      const std::string flag = r == &plot_xrange ? "--plot-xrange" : "--plot-yrange";
      if (r->empty()) continue;
      const auto parts = qrl::internal::split_list(*r, ':');
      if (parts.size() != 2)
        throw qrl::InvalidInput(flag + " = '" + *r + "' is not LO:HI: allowed is two finite numbers");
      const double lo = qrl::internal::parse_real(flag, parts[0], "LO:HI, two finite numbers");
      const double hi = qrl::internal::parse_real(flag, parts[1], "LO:HI, two finite numbers");
      if (!(lo < hi)) throw qrl::InvalidInput(flag + " = '" + *r + "': LO must be below HI");
      (r == &plot_xrange ? plot.xrange : plot.yrange) = fmt::format("{:.12g}:{:.12g}", lo, hi);
    }
    qrl::internal::plot_sweep_png(plot_file, result, plot);
    if (!quiet) std::cerr << "qrl-sweep: plot written to " << plot_file << "\n";
  }
  if (!first_stable && !result.points.empty()) {
    bool any_unstable = false;
    for (const auto& p : result.points) any_unstable |= p.status == qrl::PointStatus::unstable;
    const std::string why = "no value of the sweep gives a stable lattice (the first: " +
                            result.points.front().message + ")";
    if (any_unstable) throw qrl::UnstableLattice(why);
    throw qrl::SolverFailure(why);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-sweep", run, argc, argv); }
