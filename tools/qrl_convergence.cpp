// qrl-convergence: error against run time for one lattice, for every route to C11, C12, C44
// (issue 4 §4). One network (realization 0 of the given lattice) is solved by
//   static-cholmod   the exact reference (sparse Cholesky), or with --reference cg CG at 1e-13;
//   static-cg-<P>    CG at the tolerances of --cg-tols (default 1e-2 … 1e-12; with a CHOLMOD
//                    reference also 1e-13), one series per preconditioner P of
//                    --cg-preconditioners (where StaticOptions has cg_preconditioner:
//                    block-jacobi, two-level; otherwise block Jacobi only);
//   dynamic-*        the paper's dynamic relaxation, sampled at checkpoints (see below);
//   nonlinear        Ceres at ±ε, at its default settings (automatic formulation: least squares
//                    for k ≥ 0, LBFGS with negative stiffnesses);
// and every result is compared with the reference: a CSV row per (method, setting) with the
// wall time, the relative errors of C11, C12, C44 and their maximum, the CPU time, the values,
// and a log–log PNG of the maximum error against wall time (gnuplot; --from-csv redraws it from
// an earlier CSV without computing anything).
//
// Quantities. Everything uses the paper's two load cases, as static's Components::cubic does:
// C11 = C_11, C12 = mean(C_21, C_31) (from e_1), C44 = C_66 (from e_6).
//
// Times (steady clock, and the process CPU time beside it — on a shared machine the CPU time is
// the steadier measure; the network is generated before, generation is common to all methods):
//   static   the whole static_stiffness call (assembly, analysis/factorisation or CG, Born term);
//   nonlinear the whole nonlinear_stiffness call (four minimisations);
//   dynamic  an estimate "stopped after s steps": every run the estimate uses is cut at step
//            min(s, its final step), and the time is the sum of those runs' times up to there.
//            A run's time starts when the previous run of the same dynamic_stiffness call ended
//            (the first run's includes the call's setup). So for the paper's one-sided estimate
//            at step s, t(s) = t_e1(s) + t_e6(s); for central differences
//            t(s) = t_e1+(s) + t_e1−(s) + t_e6+(s) + t_e6−(s). The last row of each dynamic series
//            ("(converged)") is every run at its own convergence (DynamicOptions::tolerance),
//            i.e. what a dynamic_stiffness call returns and costs.
// Dynamic variants: "dynamic-central-eps<ε>" (±ε, error O(ε²)) and "dynamic-onesided-eps<ε>"
// (the +ε runs of the same call: the paper's method, error O(ε)) come from one
// central-differences call; each strain of --small-strains adds a one-sided call
// "dynamic-onesided-eps<ε'>" (error O(ε'): ~1.1·ε' relative, measured).
//
// Time to a threshold: for a dynamic series the first time after which max_rel_err stays
// ≤ threshold (an oracle stop: a real run cannot know it; its own stop is the last row); for
// static the fastest single run with max_rel_err ≤ threshold (the reference counts when it is
// CHOLMOD, not when it is CG, whose error against itself is zero by definition). The key ratio
// t_dynamic(1e-6) / t_static(1e-10) is printed for wall and CPU time.
//
// Threads: dynamic relaxation is serial; CG multiplies in parallel above 8192 block rows and
// CHOLMOD uses the BLAS's threads. For a like-for-like comparison run with OMP_NUM_THREADS=1 and
// OPENBLAS_NUM_THREADS=1 (recorded in the CSV header).
//
//   OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 qrl-convergence --cells 8
//       --csv data/convergence_N8.csv --png data/convergence_N8.png
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "app/atomic_file.hpp"
#include "app/blas_startup.hpp"
#include "app/child_process.hpp"
#include "app/cli_numbers.hpp"
#include "app/gnuplot.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/tool_main.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// --cg-preconditioners names, as qrl::from_string(…, CgPreconditioner*) reads them.
void set_preconditioner(qrl::StaticOptions& o, const std::string& name) {
  if (!qrl::from_string(name, &o.cg_preconditioner))
    throw qrl::InvalidInput("--cg-preconditioners: '" + name +
                            "' is not a preconditioner: allowed are two-level, block-jacobi, jacobi");
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// CPU time of the whole process (all threads), seconds: on a shared machine less disturbed by
// other jobs than the wall clock (with one thread, equal to it on an idle machine).
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Cubic {
  double C11 = kNaN, C12 = kNaN, C44 = kNaN;
};

// The cubic constants of a LoadCases::paper cross-check (its C is their cubic tensor).
Cubic cubic_of(const qrl::Matrix6d& C) { return {C(0, 0), C(0, 1), C(3, 3)}; }

struct Row {
  std::string method, setting;
  double wall = kNaN, cpu = kNaN;
  Cubic C;
  double err11 = kNaN, err12 = kNaN, err44 = kNaN, max_err = kNaN;
  bool is_reference = false;
  std::string detail;
};

void compare(Row& row, const Cubic& ref) {
  auto rel = [](double v, double r) { return std::abs(v - r) / std::abs(r); };
  row.err11 = rel(row.C.C11, ref.C11);
  row.err12 = rel(row.C.C12, ref.C12);
  row.err44 = rel(row.C.C44, ref.C44);
  row.max_err = std::max({row.err11, row.err12, row.err44});
  if (std::isnan(row.err11) || std::isnan(row.err12) || std::isnan(row.err44)) row.max_err = kNaN;
}

std::string format_tolerance(double t) { return fmt::format("tol={:.0e}", t); }

std::vector<double> parse_list(const std::string& flag, const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const double v = qrl::internal::parse_real(flag, item, "comma-separated numbers in (0, 1)");
    if (!(v > 0 && v < 1))
      throw qrl::InvalidInput(flag + ": " + item + " is out of range: allowed is (0, 1)");
    out.push_back(v);
  }
  if (out.empty()) throw qrl::InvalidInput(flag + " is empty: give at least one tolerance");
  return out;
}

// ---------------------------------------------------------------------------------------------
// Dynamic relaxation: the checkpoints of one dynamic_stiffness call, split into its runs.

struct Run {
  int voigt = 0;
  double strain = 0;
  double start_wall = 0, start_cpu = 0;  // since the call started, when this run began
  std::vector<qrl::DynamicCheckpoint> points;  // in step order; the last one is the stop
  std::vector<double> cpu;                     // CPU seconds since the call started, per point
};

std::vector<Run> split_runs(const std::vector<qrl::DynamicCheckpoint>& history,
                            const std::vector<double>& cpu) {
  std::vector<Run> runs;
  for (size_t k = 0; k < history.size(); ++k) {
    const auto& c = history[k];
    if (runs.empty() || c.step == 0 || c.voigt != runs.back().voigt ||
        c.strain != runs.back().strain) {
      Run r;
      r.voigt = c.voigt;
      r.strain = c.strain;
      r.start_wall = runs.empty() ? 0.0 : runs.back().points.back().wall_seconds;
      r.start_cpu = runs.empty() ? 0.0 : runs.back().cpu.back();
      runs.push_back(r);
    }
    runs.back().points.push_back(c);
    runs.back().cpu.push_back(cpu[k]);
  }
  return runs;
}

// The index of the latest checkpoint of run r at or before step s.
size_t at_step(const Run& r, long s) {
  auto it = std::upper_bound(r.points.begin(), r.points.end(), s,
                             [](long step, const qrl::DynamicCheckpoint& c) { return step < c.step; });
  return it == r.points.begin() ? 0 : static_cast<size_t>(it - r.points.begin() - 1);
}

// The estimate of the cubic constants from the given runs cut at step s, and its wall time.
// e1 and e6: the runs of load cases e_1 and e_6 (one run each for one-sided, two for central:
// the column is then the mean of (σ(±ε) − σ0)/(±ε), i.e. (σ(ε) − σ(−ε))/(2ε)).
struct DynamicSample {
  long step = 0;
  double wall = 0, cpu = 0;
  Cubic C;
  bool all_stopped = false;
};

std::vector<DynamicSample> dynamic_series(const std::vector<const Run*>& e1,
                                          const std::vector<const Run*>& e6) {
  std::vector<long> steps;
  long last = 0;
  for (const auto* group : {&e1, &e6})
    for (const Run* r : *group) {
      for (const auto& c : r->points) steps.push_back(c.step);
      last = std::max(last, r->points.back().step);
    }
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  std::vector<DynamicSample> out;
  for (long s : steps) {
    DynamicSample d;
    d.step = s;
    qrl::Vector6d col1 = qrl::Vector6d::Zero(), col6 = qrl::Vector6d::Zero();
    for (const Run* r : e1) {
      const size_t k = at_step(*r, s);
      col1 += r->points[k].column / static_cast<double>(e1.size());
      d.wall += r->points[k].wall_seconds - r->start_wall;
      d.cpu += r->cpu[k] - r->start_cpu;
    }
    for (const Run* r : e6) {
      const size_t k = at_step(*r, s);
      col6 += r->points[k].column / static_cast<double>(e6.size());
      d.wall += r->points[k].wall_seconds - r->start_wall;
      d.cpu += r->cpu[k] - r->start_cpu;
    }
    d.C = {col1(0), 0.5 * (col1(1) + col1(2)), col6(5)};
    d.all_stopped = s >= last;
    out.push_back(d);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

// First wall time after which every later row of the series stays at or below the threshold
// (rows in time order); NaN if never.
double time_to_stay_below(const std::vector<const Row*>& series, double threshold, bool cpu) {
  double t = kNaN;
  for (const Row* r : series) {
    if (r->max_err <= threshold) {
      if (std::isnan(t)) t = cpu ? r->cpu : r->wall;
    } else {
      t = kNaN;
    }
  }
  return t;
}

// Fastest single run at or below the threshold; NaN if none.
double fastest_below(const std::vector<const Row*>& rows, double threshold, bool cpu) {
  double t = kNaN;
  for (const Row* r : rows) {
    const double here = cpu ? r->cpu : r->wall;
    if (r->max_err <= threshold && !(here >= t)) t = here;
  }
  return t;
}

// Renders the plot with gnuplot (app/gnuplot.hpp: every text quoted, no shell), then writes the
// PNG through write_file_atomically. Throws qrl::Error when gnuplot fails.
void render_png(const std::string& png, const std::vector<std::string>& series_names,
                const std::vector<std::vector<const Row*>>& series, double reference_wall,
                const std::string& reference_label, const std::string& title) {
  using qrl::internal::gnuplot_quoted;
  qrl::internal::GnuplotFolder folder;
  const std::string data = "series.dat";
  {
    std::ostringstream out;
    for (size_t s = 0; s < series.size(); ++s) {
      out << "# series " << s << "\n";
      for (const Row* r : series[s]) {
        // log scale: a zero error (a value equal to the reference) cannot be drawn.
        if (r->max_err > 0 && r->wall > 0)
          out << fmt::format("{:.9e} {:.9e}\n", r->wall, r->max_err);
        else
          out << fmt::format("{:.9e} NaN\n", r->wall);
      }
      out << "\n\n";
    }
    folder.write(data, out.str());
  }
  std::ostringstream out;
  out << "set terminal pngcairo size 1100,750 enhanced font 'sans,11'\n"
      << "set output " << gnuplot_quoted(qrl::internal::GnuplotFolder::kImage) << "\n"
      << "set logscale xy\n"
      << "set format x '10^{%L}'\nset format y '10^{%L}'\n"
      << "set xlabel 'wall time (s)'\n"
      << "set ylabel 'max relative error of C11, C12, C44 vs reference'\n"
      << "set title " << gnuplot_quoted(title) << " noenhanced\n"
      << "set grid xtics ytics mxtics mytics lc rgb '#dddddd'\n"
      << "set key bmargin center horizontal maxcols 2 noenhanced\n"
      << "set yrange [1e-16:10]\n"
      << "set arrow from graph 0, first 1e-6 to graph 1, first 1e-6 nohead dt 3 lc rgb 'gray30'\n"
      << "set label '1e-6' at graph 0.005, first 1.6e-6 tc rgb 'gray30'\n"
      << "set arrow from graph 0, first 1e-10 to graph 1, first 1e-10 nohead dt 3 lc rgb 'gray30'\n"
      << "set label '1e-10' at graph 0.005, first 1.6e-10 tc rgb 'gray30'\n";
  if (reference_wall > 0 && std::isfinite(reference_wall))
    out << fmt::format("set arrow from {:.9e}, graph 0 to {:.9e}, graph 1 nohead dt 2 lc rgb 'black'\n",
                       reference_wall, reference_wall)
        << "set label " << gnuplot_quoted(reference_label)
        << fmt::format(" at {:.9e}, graph 0.03 rotate by 90 left offset -0.8,0 noenhanced\n", reference_wall);
  out << "plot ";
  for (size_t s = 0; s < series.size(); ++s) {
    const char* style = series_names[s].rfind("static", 0) == 0 ? "linespoints pt 7 ps 0.9 lw 2"
                        : series[s].size() == 1                 ? "points pt 5 ps 1.8"
                                                                : "lines lw 2";
    out << (s == 0 ? "" : ", ") << gnuplot_quoted(data) << " index " << s << " using 1:2 with "
        << style << " title " << gnuplot_quoted(series_names[s]);
  }
  out << "\n";
  folder.render_png(out.str(), png);
}

// The plotted series, one per method in order of first appearance: static CG per
// preconditioner (the reference row left out), every dynamic variant, nonlinear. The CHOLMOD or
// CG reference is drawn as a vertical line instead (its error against itself is zero).
void plot_series(const std::vector<Row>& rows, std::vector<std::string>& names,
                 std::vector<std::vector<const Row*>>& series) {
  std::vector<std::string> methods;
  for (const auto& r : rows)
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) methods.push_back(r.method);
  for (const auto& m : methods) {
    if (m == "static-cholmod") continue;
    std::vector<const Row*> s;
    bool any_value = false, failed = false;
    for (const auto& r : rows) {
      if (r.method != m || r.is_reference) continue;
      if (r.detail.rfind("failed", 0) == 0) failed = true;
      if (std::isnan(r.wall)) continue;
      s.push_back(&r);
      if (!std::isnan(r.max_err)) any_value = true;
    }
    if (s.empty()) continue;
    std::string name = m;
    if (m.rfind("static-cg-", 0) == 0)
      name = fmt::format("static CG, {} ({} ... {})", m.substr(10), s.front()->setting, s.back()->setting);
    else if (m == "nonlinear")
      name = "nonlinear (Ceres, defaults)";
    if (failed) name += any_value ? " (failed at the end)" : ": failed, no value";
    names.push_back(name);
    series.push_back(s);
  }
}

// Splits one CSV line (RFC 4180: fields with commas or quotes are quoted, "" is a quote).
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        f.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        f.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      f.emplace_back();
    } else {
      f.back() += c;
    }
  }
  return f;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// One data row of this tool's CSV.
Row parse_row(const std::string& line) {
  const std::vector<std::string> f = split_csv(line);
  if (f.size() != 13) throw qrl::InvalidInput("--from-csv: expected 13 fields, not " + std::to_string(f.size()) + ": " + line);
  auto num = [](const std::string& t) { return t == "nan" ? kNaN : std::strtod(t.c_str(), nullptr); };
  Row r;
  r.method = f[0];
  r.setting = f[1];
  r.wall = num(f[2]);
  r.err11 = num(f[3]);
  r.err12 = num(f[4]);
  r.err44 = num(f[5]);
  r.max_err = num(f[6]);
  r.cpu = num(f[7]);
  r.C = {num(f[8]), num(f[9]), num(f[10])};
  r.is_reference = r.setting.find("reference") != std::string::npos;
  r.detail = f[12];
  return r;
}

// --from-csv: redraw the PNG of an earlier run from its CSV.
int replot(const std::string& csv, const std::string& png) {
  std::ifstream in(csv);
  if (!in) throw qrl::InvalidInput("--from-csv: cannot read " + csv);
  std::string line, title;
  std::vector<Row> rows;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.rfind("# qrl-convergence: ", 0) == 0 && title.empty()) {
      title = line.substr(19);
    } else if (line.empty() || line[0] == '#') {
      continue;
    } else if (!header) {
      header = true;  // the column names
    } else {
      rows.push_back(parse_row(line));
    }
  }
  if (rows.empty()) throw qrl::InvalidInput("--from-csv: no rows in " + csv);
  const Row* ref = nullptr;
  for (const auto& r : rows)
    if (r.is_reference && ref == nullptr) ref = &r;
  const size_t at = title.find("reference: ");
  const std::string reference_text = at == std::string::npos ? "reference" : title.substr(at + 11);
  std::vector<std::string> names;
  std::vector<std::vector<const Row*>> series;
  plot_series(rows, names, series);
  render_png(png, names, series, ref ? ref->wall : 0.0,
             fmt::format("reference: {} ({:.2f} s)", reference_text, ref ? ref->wall : kNaN), title);
  return 0;
}

int run(int argc, char** argv) {
  qrl::QrlParameters p;
  p.cells = 8;
  p.kdev = 0.67;
  qrl::internal::NumberOptions numbers;
  std::string reference = "cholmod", cg_list = "1e-2,1e-3,1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10,1e-11,1e-12";
  std::string csv, png;
  double strain = 1e-4, dyn_tol = 1e-9, reference_cg_tol = 1e-13;
  std::string small_strains = "1e-6,1e-7";
  int interval = 100, max_steps = 400000;
  bool no_nonlinear = false, no_dynamic = false, quiet = false;

  CLI::App app{"qrl-convergence: error against wall time of the static (CHOLMOD, CG), dynamic and "
               "nonlinear routes to C11, C12, C44 of one lattice (realization 0), as CSV and a "
               "log-log PNG"};
  app.set_help_flag("-h,--help", "Print this help and exit");
  numbers.add_int(app, "--cells", p.cells, "FCC cells per box side N", qrl::internal::kCellsAllowed, 1, qrl::internal::kMaxCells, true);
  numbers.add_real(app, "--kdev", p.kdev, "displacement amplitude k_dev", "0 <= kdev < 1", [](double v) { return v >= 0 && v < 1; }, true);
  numbers.add_real(app, "--acut", p.a_cut, "bond cutoff, units of d", "acut > 0", [](double v) { return v > 0; }, true);
  numbers.add_real(app, "--cphi0", p.c_phi0, "angular stiffness, units of cL*d^2 (0: none)", "any finite real", [](double) { return true; }, true);
  numbers.add_real(app, "--lmin", p.L_min, "angle-shell lower bound, units of d", "0 <= lmin <= acut", [](double v) { return v >= 0; }, true);
  numbers.add_uint64(app, "--seed", p.seed, "random seed (realization 0 is used)", true);
  app.add_option("--reference", reference,
                 "cholmod: CHOLMOD is the reference; cg: CG at --reference-cg-tol (when CHOLMOD is "
                 "too costly)")
      ->check(CLI::IsMember({"cholmod", "cg"}))
      ->capture_default_str();
  numbers.add_real(app, "--reference-cg-tol", reference_cg_tol, "CG tolerance of the cg reference", "0 < tol < 1", [](double v) { return v > 0 && v < 1; }, false);
  app.add_option("--cg-tols", cg_list, "comma-separated CG tolerances")->capture_default_str();
  std::string preconditioner_list = qrl::to_string(qrl::StaticOptions{}.cg_preconditioner);
  app.add_option("--cg-preconditioners", preconditioner_list,
                 "comma-separated CG preconditioners, one CG series each (the first also for the "
                 "cg reference); as StaticOptions::cg_preconditioner where this qrl has it")
      ->capture_default_str();
  numbers.add_real(app, "--strain", strain, "dynamic (central and one-sided) strain eps", "0 < strain <= 0.1", [](double v) { return v > 0 && v <= 0.1; }, false);
  app.add_option("--small-strains", small_strains,
                 "comma-separated strains of extra one-sided dynamic calls (empty: none)")
      ->capture_default_str();
  numbers.add_real(app, "--dynamic-tol", dyn_tol, "dynamic stopping tolerance (relative stress change over 1000 steps)", "0 < tol < 1", [](double v) { return v > 0 && v < 1; }, false);
  numbers.add_int(app, "--checkpoint-interval", interval, "dynamic: steps between samples", "integer >= 1", 1, 1000000, false);
  numbers.add_int(app, "--max-steps", max_steps, "dynamic: step limit per run", "integer >= 1000", 1000, 1000000000, false);
  app.add_flag("--no-nonlinear", no_nonlinear, "skip the nonlinear (Ceres) route");
  app.add_flag("--no-dynamic", no_dynamic, "skip the dynamic routes");
  app.add_option("--csv", csv, "write the rows as CSV to FILE (required unless --from-csv)");
  std::string from_csv;
  app.add_option("--from-csv", from_csv,
                 "redraw --png from the CSV of an earlier run (nothing is computed)");
  app.add_option("--png", png, "write the log-log plot as PNG to FILE (gnuplot)");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");
  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-convergence",
                                                          qrl::internal::kSeeHelp))
    return *stop;
  qrl::internal::check_file_options(app, {"--from-csv"}, {"--csv", "--png"});
  numbers.convert();
  qrl::internal::settle_default_lmin(p, app.count("--lmin") > 0, p.a_cut, p.c_phi0 != 0);
  if (!from_csv.empty()) {
    if (png.empty()) throw qrl::InvalidInput("--from-csv needs --png");
    return replot(from_csv, png);
  }
  if (csv.empty()) throw qrl::InvalidInput("--csv FILE is required");
  const std::vector<double> cg_tols = parse_list("--cg-tols", cg_list);
  std::vector<std::string> preconditioners;
  {
    std::stringstream in(preconditioner_list);
    std::string item;
    while (std::getline(in, item, ',')) {
      qrl::StaticOptions check;
      set_preconditioner(check, item);  // refuses an unknown name
      preconditioners.push_back(item);
    }
    if (preconditioners.empty()) throw qrl::InvalidInput("--cg-preconditioners is empty");
  }
  qrl::validate(p);
  {
    qrl::StaticOptions sizing;  // the reference dominates: CHOLMOD, or CG
    sizing.solver = reference == "cholmod" ? qrl::LinearSolver::cholmod : qrl::LinearSolver::cg;
    qrl::internal::require_memory(qrl::internal::lattice_memory_case(p, "static", sizing, 1, 0),
                                  "N = " + std::to_string(p.cells));
  }
  auto progress = [&](const std::string& line) {
    if (!quiet) std::cerr << "qrl-convergence: " << line << std::endl;
  };
  const char* omp = std::getenv("OMP_NUM_THREADS");
  const char* blas = std::getenv("OPENBLAS_NUM_THREADS");
  if (omp == nullptr || std::string(omp) != "1")
    progress("note: OMP_NUM_THREADS is not 1, so CG may use several threads while dynamic "
             "relaxation uses one");

  auto t = Clock::now();
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  progress(fmt::format("N = {}: {} particles, {} bonds, {} angle springs (generated in {:.2f} s)",
                       p.cells, net.particle_count(), net.bonds().size(), net.angles().size(),
                       seconds_since(t)));

  std::vector<Row> rows;
  rows.reserve(100000);
  // Static rows: method, setting, the call.
  auto static_row = [&](const std::string& method, const std::string& setting,
                        const qrl::StaticOptions& o) {
    Row row;
    row.method = method;
    row.setting = setting;
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    try {
      const qrl::StiffnessResult r = qrl::static_stiffness(net, o);
      row.wall = seconds_since(t0);
      row.cpu = cpu_seconds() - c0;
      row.C = {r.paper.C11, r.paper.C12, r.paper.C44};
      row.detail = fmt::format("residual {:.2e}; {}", r.diagnostics.residual,
                               r.diagnostics.solver == "cg"
                                   ? fmt::format("{} iterations", r.diagnostics.iterations)
                                   : fmt::format("rcond {:.2e}, factor nnz {}", r.diagnostics.rcond,
                                                 r.diagnostics.factor_nonzeros));
    } catch (const qrl::SolverFailure& e) {
      row.wall = seconds_since(t0);
      row.cpu = cpu_seconds() - c0;
      row.detail = std::string("failed: ") + e.what();
    }
    progress(fmt::format("{} {}: {:.3f} s (cpu {:.3f} s), {}", method, setting, row.wall, row.cpu,
                         row.detail));
    return row;
  };

  qrl::StaticOptions base;
  base.components = qrl::Components::cubic;
  // Unknown preconditioner names are refused by static_stiffness only when CG runs: probe each on
  // a small lattice before the (possibly long) reference.
  {
    qrl::QrlParameters small = p;
    small.cells = 3;
    small.a_cut = 1.9;
    small.L_min = std::min(small.L_min, small.a_cut);
    const qrl::Network probe = qrl::make_quasi_random_network(small, 0);
    for (const auto& pre : preconditioners) {
      qrl::StaticOptions o = base;
      o.solver = qrl::LinearSolver::cg;
      o.cg_tolerance = 1e-2;
      set_preconditioner(o, pre);
      try {
        qrl::static_stiffness(probe, o);
      } catch (const qrl::InvalidInput& e) {
        throw qrl::InvalidInput(std::string("--cg-preconditioners: ") + e.what());
      } catch (const qrl::Error&) {
        // an unstable or unconverged probe says nothing about the name
      }
    }
  }
  // The reference (its row is compared with itself).
  {
    qrl::StaticOptions o = base;
    o.solver = reference == "cholmod" ? qrl::LinearSolver::cholmod : qrl::LinearSolver::cg;
    o.cg_tolerance = reference_cg_tol;
    // The default limit: a failing CG costs O(k³) in block_cg's condition estimate (a dense k×k
    // Lanczos matrix, k = iterations), so a much larger limit would hang rather than fail.
    o.cg_max_iterations = 20000;
    set_preconditioner(o, preconditioners.front());
    Row row = static_row(reference == "cholmod" ? "static-cholmod" : "static-cg-" + preconditioners.front(),
                         reference == "cholmod" ? "reference" : format_tolerance(reference_cg_tol) + " (reference)",
                         o);
    if (!row.detail.empty() && row.detail.rfind("failed", 0) == 0)
      throw qrl::SolverFailure("the reference failed: " + row.detail);
    row.is_reference = true;
    rows.push_back(row);
  }
  const Cubic ref = rows.front().C;
  const double reference_wall = rows.front().wall;
  const std::string reference_text =
      reference == "cholmod" ? "static CHOLMOD"
                             : fmt::format("static CG ({}) at tolerance {:.0e}",
                                           preconditioners.front(), reference_cg_tol);
  // The CG sweep (with a CHOLMOD reference also at the CG reference tolerance, as a check of
  // the reference itself).
  std::vector<double> sweep = cg_tols;
  if (reference == "cholmod" &&
      std::find(sweep.begin(), sweep.end(), reference_cg_tol) == sweep.end())
    sweep.push_back(reference_cg_tol);
  for (const auto& pre : preconditioners)
    for (double tol : sweep) {
      qrl::StaticOptions o = base;
      o.solver = qrl::LinearSolver::cg;
      o.cg_tolerance = tol;
      // The default limit: a failing CG costs O(k³) in block_cg's condition estimate (a dense k×k
    // Lanczos matrix, k = iterations), so a much larger limit would hang rather than fail.
    o.cg_max_iterations = 20000;
      set_preconditioner(o, pre);
      rows.push_back(static_row("static-cg-" + pre, format_tolerance(tol), o));
    }

  // Dynamic.
  std::vector<std::string> dynamic_methods;
  auto dynamic_call = [&](double eps, bool central) {
    std::vector<qrl::DynamicCheckpoint> history;
    std::vector<double> cpu;
    const double cpu0 = cpu_seconds();
    qrl::DynamicOptions o;
    o.bond_stiffness = p.c_L;
    o.dmin_over_d = 1.0 - p.kdev;
    o.strain = eps;
    o.central_differences = central;
    o.tolerance = dyn_tol;
    o.max_steps = max_steps;
    o.checkpoint_interval = interval;
    o.checkpoint = [&history, &cpu, cpu0](const qrl::DynamicCheckpoint& c) {
      history.push_back(c);
      cpu.push_back(cpu_seconds() - cpu0);
    };
    if (!quiet) o.progress = progress;
    std::string failure;
    double wall = kNaN;
    try {
      const qrl::DynamicResult r = qrl::dynamic_stiffness(net, o);
      wall = r.wall_seconds;
      progress(fmt::format("dynamic eps {:g}{}: {} steps in {:.2f} s (dt {:.5g}, friction {:.5g})",
                           eps, central ? " central" : " one-sided", r.total_steps, r.wall_seconds,
                           r.time_step, r.friction));
    } catch (const qrl::SolverFailure& e) {
      failure = e.what();
      progress(std::string("dynamic failed (its checkpoints so far are kept): ") + failure);
    }
    return std::make_tuple(split_runs(history, cpu), failure, wall);
  };
  auto add_dynamic = [&](const std::string& method, const std::vector<Run>& runs,
                         const std::vector<int>& e1, const std::vector<int>& e6,
                         const std::string& failure, const std::string& note) {
    std::vector<const Run*> r1, r6;
    for (int i : e1)
      if (i < static_cast<int>(runs.size())) r1.push_back(&runs[static_cast<size_t>(i)]);
    for (int i : e6)
      if (i < static_cast<int>(runs.size())) r6.push_back(&runs[static_cast<size_t>(i)]);
    if (r1.size() != e1.size() || r6.size() != e6.size()) {
      Row row;
      row.method = method;
      row.setting = "incomplete";
      row.detail = "failed: " + failure;
      rows.push_back(row);
      return;
    }
    for (const auto& s : dynamic_series(r1, r6)) {
      Row row;
      row.method = method;
      row.setting = fmt::format("steps={}", s.step);
      row.wall = s.wall;
      row.cpu = s.cpu;
      row.C = s.C;
      if (s.all_stopped) {
        row.setting += " (converged)";
        row.detail = failure.empty() ? note : "failed: " + failure;
      }
      rows.push_back(row);
    }
    dynamic_methods.push_back(method);
  };
  if (!no_dynamic) {
    progress(fmt::format("dynamic relaxation, central differences at eps = +-{:g}", strain));
    const auto [runs, failure, wall] = dynamic_call(strain, true);
    (void)wall;
    // Runs in call order: e1+, e1-, e6+, e6-.
    add_dynamic(fmt::format("dynamic-central-eps{:g}", strain), runs, {0, 1}, {2, 3}, failure,
                fmt::format("central differences, eps = +-{:g}, tolerance {:g}", strain, dyn_tol));
    add_dynamic(fmt::format("dynamic-onesided-eps{:g}", strain), runs, {0}, {2}, failure,
                fmt::format("one-sided (the +eps runs of the central call), eps = {:g}", strain));
    std::stringstream in(small_strains);
    std::string item;
    while (std::getline(in, item, ',')) {
      if (item.empty()) continue;
      const double eps = qrl::internal::parse_real("--small-strains", item, "0 < strain <= 0.1");
      if (!(eps > 0 && eps <= 0.1))
        throw qrl::InvalidInput("--small-strains: " + item + " is out of range: allowed is 0 < strain <= 0.1");
      progress(fmt::format("dynamic relaxation, one-sided at eps = {:g}", eps));
      const auto [runs_s, failure_s, wall_s] = dynamic_call(eps, false);
      (void)wall_s;
      add_dynamic(fmt::format("dynamic-onesided-eps{:g}", eps), runs_s, {0}, {1}, failure_s,
                  fmt::format("one-sided, eps = {:g}, tolerance {:g}", eps, dyn_tol));
    }
  }

  // Nonlinear (Ceres) at its defaults.
  if (!no_nonlinear) {
    progress("nonlinear (Ceres, defaults)");
    Row row;
    row.method = "nonlinear";
    qrl::NonlinearOptions o;
    row.setting = fmt::format("defaults (automatic formulation; eps {:g}; gradient tol {:g})", o.strain,
                              o.gradient_tolerance);
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    try {
      const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, o);
      row.wall = seconds_since(t0);
      row.cpu = cpu_seconds() - c0;
      row.C = cubic_of(r.C);
      int iterations = 0;
      double force = 0;
      for (const auto& s : r.solves) {
        iterations += s.iterations;
        force = std::max(force, s.relative_force);
      }
      row.detail = fmt::format("{}: {} iterations, largest relative residual force {:.2e}, own error estimate {:.2e}",
                               r.formulation, iterations, force, r.error_estimate);
    } catch (const qrl::Error& e) {
      row.wall = seconds_since(t0);
      row.cpu = cpu_seconds() - c0;
      row.detail = std::string("failed: ") + e.what();
    }
    progress(fmt::format("nonlinear: {:.2f} s, {}", row.wall, row.detail));
    rows.push_back(row);
  }

  for (auto& r : rows) compare(r, ref);

  // Series (in row order, which is time order within each method).
  auto series_of = [&](const std::string& method, bool skip_reference) {
    std::vector<const Row*> s;
    for (const auto& r : rows)
      if (r.method == method && !(skip_reference && r.is_reference) && !std::isnan(r.wall))
        s.push_back(&r);
    return s;
  };
  std::vector<std::string> names;
  std::vector<std::vector<const Row*>> series;
  plot_series(rows, names, series);

  // Times to thresholds and the key ratio.
  std::vector<const Row*> static_candidates;
  for (const auto& r : rows)
    if (r.method.rfind("static", 0) == 0 && (!r.is_reference || reference == "cholmod"))
      static_candidates.push_back(&r);
  std::vector<const Row*> cg_rows;
  for (const auto& pre : preconditioners)
    for (const Row* r : series_of("static-cg-" + pre, true)) cg_rows.push_back(r);
  std::ostringstream summary;
  summary << fmt::format("reference: {} ({:.3f} s, cpu {:.3f} s): C11 {:.12g}, C12 {:.12g}, C44 {:.12g}\n",
                         reference_text, reference_wall, rows.front().cpu, ref.C11, ref.C12, ref.C44);
  double t_static_10[2];
  for (int clock = 0; clock < 2; ++clock) {
    const bool cpu = clock == 1;
    t_static_10[clock] = fastest_below(static_candidates, 1e-10, cpu);
    summary << fmt::format("static to max_rel_err <= 1e-10 ({}): {:.4f} s (fastest of {}; CG alone {:.4f} s",
                           cpu ? "cpu" : "wall", t_static_10[clock],
                           reference == "cholmod" ? "CHOLMOD and CG" : "CG",
                           fastest_below(cg_rows, 1e-10, cpu));
    for (const auto& pre : preconditioners)
      summary << fmt::format("; {} {:.4f} s", pre, fastest_below(series_of("static-cg-" + pre, true), 1e-10, cpu));
    summary << ")\n";
  }
  for (size_t k = 0; k < dynamic_methods.size(); ++k) {
    const auto s = series_of(dynamic_methods[k], false);
    double floor = std::numeric_limits<double>::infinity();
    for (const Row* r : s) floor = std::min(floor, r->max_err);
    const Row* last = s.empty() ? nullptr : s.back();
    summary << fmt::format("{}: at convergence {:.3f} s (cpu {:.3f} s) with error {:.2e}; smallest error {:.2e}",
                           dynamic_methods[k], last ? last->wall : kNaN, last ? last->cpu : kNaN,
                           last ? last->max_err : kNaN, floor);
    for (int clock = 0; clock < 2; ++clock) {
      const bool cpu = clock == 1;
      const double t6 = time_to_stay_below(s, 1e-6, cpu);
      summary << fmt::format("; {}: to max_rel_err <= 1e-6 (and staying there) {}, key ratio "
                             "t_dyn(1e-6)/t_static(1e-10) = {}",
                             cpu ? "cpu" : "wall",
                             std::isnan(t6) ? std::string("never") : fmt::format("{:.3f} s", t6),
                             std::isnan(t6) ? std::string("n/a") : fmt::format("{:.1f}", t6 / t_static_10[clock]));
    }
    summary << "\n";
  }
  for (const auto& r : rows)
    if (r.method == "nonlinear")
      summary << fmt::format("nonlinear: {:.3f} s (cpu {:.3f} s), {}\n", r.wall, r.cpu,
                             std::isnan(r.max_err) ? r.detail : fmt::format("max_rel_err {:.2e}", r.max_err));
  std::cout << summary.str();

  const std::string title = fmt::format(
      "N = {} ({} particles), k_dev = {:g}{}; reference: {}", p.cells, net.particle_count(), p.kdev,
      has_angle_springs(p) ? fmt::format(", c_phi0 = {:g}, L_min = {:g}", p.c_phi0, p.L_min) : "",
      reference_text);
  qrl::internal::write_file_atomically(csv, [&](std::ostream& out) {
    out << "# qrl-convergence: " << title << "\n";
    out << fmt::format("# lattice: cells {}, kdev {:g}, acut {:g}, cphi0 {:g}, lmin {:g}, seed {}, "
                       "realization 0; {} particles, {} bonds, {} angle springs\n",
                       p.cells, p.kdev, p.a_cut, p.c_phi0, p.L_min, p.seed, net.particle_count(),
                       net.bonds().size(), net.angles().size());
    out << fmt::format("# threads: OMP_NUM_THREADS={} OPENBLAS_NUM_THREADS={}; CG "
                       "preconditioner(s): {}; dynamic: dt and friction of the paper (c_L, d_min/d "
                       "= 1 - k_dev), checkpoints every {} steps, tolerance {:g}\n",
                       omp ? omp : "(unset)", blas ? blas : "(unset)", preconditioner_list,
                       interval, dyn_tol);
    out << "# errors: |C - C_ref|/|C_ref| for C11 = C_11, C12 = mean(C_21, C_31), C44 = C_66 (the "
           "paper's load cases e_1 and e_6; static with Components::cubic)\n";
    out << "# wall_time_s: static and nonlinear the whole call on the generated network; dynamic "
           "at steps=s the sum over the runs the estimate uses (e_1 and e_6; +-eps for central) "
           "of each run's wall time up to step min(s, its final step), a run starting when the "
           "previous run of the same call ended\n";
    for (const auto& line : [&] {
           std::vector<std::string> l;
           std::stringstream in(summary.str());
           std::string x;
           while (std::getline(in, x)) l.push_back(x);
           return l;
         }())
      out << "# " << line << "\n";
    out << "method,setting,wall_time_s,rel_err_C11,rel_err_C12,rel_err_C44,max_rel_err,"
           "cpu_time_s,C11,C12,C44,reference,detail\n";
    for (const auto& r : rows)
      out << fmt::format("{},{},{:.6f},{:.6e},{:.6e},{:.6e},{:.6e},{:.6f},{:.15g},{:.15g},{:.15g},{},{}\n",
                         csv_field(r.method), csv_field(r.setting), r.wall, r.err11, r.err12,
                         r.err44, r.max_err, r.cpu, r.C.C11, r.C.C12, r.C.C44, reference,
                         csv_field(r.detail));
  });
  progress("wrote " + csv);
  if (!png.empty()) {
    render_png(png, names, series, reference_wall,
               fmt::format("reference: {} ({:.2f} s)", reference_text, reference_wall), title);
    progress("wrote " + png);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-convergence", run, argc, argv); }
