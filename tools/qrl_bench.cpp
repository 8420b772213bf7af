// qrl-bench: every route to C side by side, for several lattice sizes, each case in a child
// process so that its peak resident memory is its own: static with CHOLMOD (METIS or AMD
// ordering), static with block CG (two-level, block-Jacobi or Jacobi preconditioner), CG with
// Eigen's incomplete Cholesky (one column at a time), and the paper's dynamic relaxation (central
// differences, stopped at 1e-6 or 1e-8). Prints a table and optionally writes CSV. Not a test: it
// measures. The error of each row is the largest relative error of C11, C12, C44 against the most
// exact result of its size (CHOLMOD if it ran, else two-level CG at tolerance 1e-13).
//
//   qrl-bench --cells 5,10,20,30,40,60 --angles both --csv data/bench.csv
//
// With --targets it runs the performance issue's cases instead, as the user's commands
// (app/bench_targets.hpp), and with --baseline DIR the same commands of an earlier build beside
// them:
//   qrl-bench --targets --baseline /path/to/milestone-1/build --csv data/bench_targets.csv
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "app/atomic_file.hpp"
#include "qrl_bench/bench_run.hpp"
#include "qrl_bench/bench_table.hpp"
#include "qrl_bench/bench_targets.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
#include "app/option_groups.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/tool_main.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "studies/benchmark.hpp"

namespace {

// The folder of this executable, where the other tools of its build are.
std::string own_folder() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) throw qrl::Error("cannot find this program's folder: " + error.message());
  return self.parent_path().string();
}

int run_targets(const std::vector<qrl::internal::BenchTarget>& targets, const std::string& baseline,
                int baseline_max_cells, int repeats, const std::string& csv) {
  if (!baseline.empty() && !std::filesystem::is_directory(baseline))
    throw qrl::InvalidInput("--baseline " + baseline + ": not a folder");
  const std::string here = own_folder();
  qrl::internal::print_bench_target_header(std::cout);
  std::vector<qrl::internal::BenchTargetRow> rows;
  for (const auto& target : targets) {
    std::vector<std::pair<std::string, std::string>> builds = {{here, "this"}};
    if (!baseline.empty() && target.cells <= baseline_max_cells) builds.emplace_back(baseline, "baseline");
    for (const auto& [folder, build] : builds) {
      rows.push_back(qrl::internal::run_bench_target(target, folder, build, repeats));
      qrl::internal::print_bench_target_row(std::cout, rows.back());
      std::cout.flush();
    }
  }
  if (!csv.empty())
    qrl::internal::write_file_atomically(csv, [&](std::ostream& out) { qrl::internal::write_bench_target_csv(out, rows); });
  return 0;
}

// What the command line gives.
struct Command {
  std::string cells_list = "5,10,20,30,40,60", angles = "both", csv;
  std::string solvers_list =
      "cholmod-metis,cholmod-amd,cg-two-level,cg-block-jacobi,cg-jacobi,cg-ic,dynamic-1e-6,dynamic-1e-8";
  qrl::QrlParameters p;
  double tol = 1e-6;
  int max_cholmod = 15, max_slow = 20;
  qrl::internal::NumberOptions numbers;
  bool targets = false, fracture_targets = false;
  int targets_max_cells = 80, baseline_max_cells = 60, repeats = 3;
  std::string baseline, only;
};

void add_stage_options(CLI::App& app, Command& c) {
  auto& numbers = c.numbers;
  app.add_option("--cells", c.cells_list,
                 "comma-separated N, each an " + qrl::internal::integer_range_text(1, qrl::internal::kMaxCells) +
                     " " + qrl::internal::kCellsCondition)
      ->capture_default_str();
  app.add_option("--solvers", c.solvers_list,
                 "comma-separated: cholmod-metis, cholmod-amd, cg-two-level, cg-block-jacobi, "
                 "cg-jacobi, cg-ic, dynamic-<tol>")
      ->capture_default_str();
  app.add_option("--angles", c.angles, "no: c_phi0 = 0; yes: --cphi0 (default 1) at --lmin; both")
      ->check(CLI::IsMember({"no", "yes", "both"}))
      ->capture_default_str();
  numbers.add_int(app, "--max-slow-cells", c.max_slow,
                  "skip block-Jacobi, Jacobi, incomplete Cholesky and dynamic above this N", 0, 100000, false);
  qrl::internal::add_ranged_option(app, numbers, "--kdev", c.p.kdev, "displacement amplitude k_dev",
                                   qrl::allowed::kdev, false);
  c.p.c_phi0 = 1.0;
  qrl::internal::add_ranged_option(app, numbers, "--cphi0", c.p.c_phi0, "in units of cL*d^2, for the runs with angles",
                                   qrl::allowed::c_phi0, false);
  qrl::internal::add_ranged_option(app, numbers, "--lmin", c.p.L_min, "in units of d", qrl::allowed::L_min, false);
  numbers.add_real(app, "--cg-tol", c.tol, "CG relative residual tolerance", "0 < cg-tol < 1",
                   [](double v) { return v > 0 && v < 1; }, false);
  numbers.add_int(app, "--max-cholmod-cells", c.max_cholmod, "skip CHOLMOD above this N", 0, 100000, false);
  app.add_option("--csv", c.csv, "write the rows as CSV");
}

void add_target_options(CLI::App& app, Command& c) {
  app.add_flag("--targets", c.targets,
               "run the performance targets instead (qrl-stiffness and qrl-calibrate commands, each in a "
               "process of its own, process wall time and peak memory)");
  app.add_flag("--fracture-targets", c.fracture_targets,
               "run the fracture issue's cases instead (qrl-fracture and qrl-strength commands at N = 10 and 20, "
               "as --targets runs its own)");
  app.add_option("--only", c.only, "--targets, --fracture-targets: run only the cases whose name contains TEXT");
  c.numbers.add_int(app, "--targets-max-cells", c.targets_max_cells,
                    "--targets, --fracture-targets: leave out the cases above this N", 10, 100000, false);
  c.numbers.add_int(app, "--repeats", c.repeats,
                    "--targets: the best of this many runs of each case (a case over 20 s runs once)", 1, 100, false);
  app.add_option("--baseline", c.baseline,
                 "--targets: also run each command with the qrl-stiffness and qrl-calibrate in this folder "
                 "(an earlier build), side by side");
  c.numbers.add_int(app, "--baseline-max-cells", c.baseline_max_cells,
                    "--baseline: leave out its cases above this N (an earlier build may need far more time and memory)",
                    10, 100000, false);
}

// The solver stages of every size, each case sized before the first one runs.
int run_stages(const Command& c, const std::vector<int>& cells, const std::vector<std::string>& solvers) {
  const auto& p = c.p;
  std::cout << "BLAS in use: " << qrl::internal::blas_in_use() << "\n";
  std::cout << fmt::format("k_dev {}, L_min {}, cg tol {:g}; with angles c_phi0 = {}\n", p.kdev, p.L_min, c.tol, p.c_phi0);
  qrl::internal::print_bench_header(std::cout);
  std::vector<double> angle_values;
  if (c.angles != "yes") angle_values.push_back(0.0);
  if (c.angles != "no") angle_values.push_back(p.c_phi0);
  auto lattice = [&](int n, double cphi0) {
    qrl::QrlParameters q = p;
    q.cells = n;
    q.c_phi0 = cphi0;
    return q;
  };
  for (const double cphi0 : angle_values)
    for (const int n : cells)
      for (const auto& solver : solvers) {
        const qrl::QrlParameters q = lattice(n, cphi0);
        qrl::validate(q);
        if (!qrl::internal::bench_case_skipped(n, solver, c.max_cholmod, c.max_slow))
          qrl::internal::require_memory(qrl::internal::bench_memory_case(q, solver),
                                        "N = " + std::to_string(n) + ", " + solver);
      }
  std::vector<qrl::internal::BenchRow> rows;
  for (const double cphi0 : angle_values)
    for (const int n : cells) {
      std::vector<std::string> here;
      for (const auto& solver : solvers)
        if (!qrl::internal::bench_case_skipped(n, solver, c.max_cholmod, c.max_slow)) here.push_back(solver);
      for (const auto& row : qrl::internal::run_bench_size(lattice(n, cphi0), here, c.tol)) {
        qrl::internal::print_bench_row(std::cout, row);
        std::cout.flush();
        rows.push_back(row);
      }
    }
  if (!c.csv.empty())
    qrl::internal::write_file_atomically(c.csv, [&](std::ostream& out) { qrl::internal::write_bench_csv(out, rows, p); });
  return 0;
}

int run(int argc, char** argv) {
  Command c;
  CLI::App app{"qrl-bench: static solver stages side by side (each case in its own process)"};
  app.set_help_flag("-h,--help", "Print this help and exit");
  add_stage_options(app, c);
  add_target_options(app, c);
  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-bench",
                                                          qrl::internal::kSeeHelpRanges))
    return *stop;
  c.numbers.convert();
  const std::vector<std::string> solvers = qrl::internal::parse_bench_solvers(c.solvers_list);
  const std::vector<int> cells = qrl::internal::parse_bench_cells(c.cells_list, c.p);
  qrl::internal::check_file_options(app, {}, {"--csv"});
  if (c.targets && c.fracture_targets)
    throw qrl::InvalidInput("--targets conflicts with --fracture-targets: run one set at a time");
  if (c.targets || c.fracture_targets) {
    std::vector<qrl::internal::BenchTarget> cases;
    for (const auto& t : c.targets ? qrl::internal::performance_targets(c.targets_max_cells)
                                   : qrl::internal::fracture_targets(c.targets_max_cells))
      if (t.name.find(c.only) != std::string::npos) cases.push_back(t);
    if (cases.empty()) throw qrl::InvalidInput("--only '" + c.only + "': no case's name contains it");
    return run_targets(cases, c.baseline, c.baseline_max_cells, c.repeats, c.csv);
  }
  return run_stages(c, cells, solvers);
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-bench", run, argc, argv); }
