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
#include "app/bench_run.hpp"
#include "app/bench_table.hpp"
#include "app/bench_targets.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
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

int run(int argc, char** argv) {
  std::string cells_list = "5,10,20,30,40,60", angles = "both", csv;
  std::string solvers_list =
      "cholmod-metis,cholmod-amd,cg-two-level,cg-block-jacobi,cg-jacobi,cg-ic,dynamic-1e-6,dynamic-1e-8";
  qrl::QrlParameters p;
  double tol = 1e-6;
  int max_cholmod = 15, max_slow = 20;
  qrl::internal::NumberOptions numbers;
  CLI::App app{"qrl-bench: static solver stages side by side (each case in its own process)"};
  app.set_help_flag("-h,--help", "Print this help and exit");
  app.add_option("--cells", cells_list,
                 "comma-separated N, each an " + qrl::internal::integer_range_text(1, qrl::internal::kMaxCells) +
                     " " + qrl::internal::kCellsCondition)
      ->capture_default_str();
  app.add_option("--solvers", solvers_list,
                 "comma-separated: cholmod-metis, cholmod-amd, cg-two-level, cg-block-jacobi, "
                 "cg-jacobi, cg-ic, dynamic-<tol>")
      ->capture_default_str();
  app.add_option("--angles", angles, "no: c_phi0 = 0; yes: --cphi0 (default 1) at --lmin; both")
      ->check(CLI::IsMember({"no", "yes", "both"}))
      ->capture_default_str();
  numbers.add_int(app, "--max-slow-cells", max_slow,
                  "skip block-Jacobi, Jacobi, incomplete Cholesky and dynamic above this N",
                  0, 100000, false);
  numbers.add_real(app, "--kdev", p.kdev, "displacement amplitude k_dev", "0 <= kdev < 1",
                   [](double v) { return v >= 0 && v < 1; }, false);
  p.c_phi0 = 1.0;
  numbers.add_real(app, "--cphi0", p.c_phi0, "in units of cL*d^2, for the runs with angles",
                   "any finite real", [](double) { return true; }, false);
  numbers.add_real(app, "--lmin", p.L_min, "in units of d", "0 <= lmin <= acut",
                   [](double v) { return v >= 0; }, false);
  numbers.add_real(app, "--cg-tol", tol, "CG relative residual tolerance", "0 < cg-tol < 1",
                   [](double v) { return v > 0 && v < 1; }, false);
  numbers.add_int(app, "--max-cholmod-cells", max_cholmod, "skip CHOLMOD above this N",
                  0, 100000, false);
  app.add_option("--csv", csv, "write the rows as CSV");
  bool targets = false;
  int targets_max_cells = 80, baseline_max_cells = 60, repeats = 3;
  std::string baseline;
  app.add_flag("--targets", targets,
               "run the performance targets instead (qrl-stiffness and qrl-calibrate commands, each in a "
               "process of its own, process wall time and peak memory)");
  bool fracture_targets = false;
  app.add_flag("--fracture-targets", fracture_targets,
               "run the fracture issue's cases instead (qrl-fracture and qrl-strength commands at N = 10 and 20, "
               "as --targets runs its own)");
  std::string only;
  app.add_option("--only", only, "--targets, --fracture-targets: run only the cases whose name contains TEXT");
  numbers.add_int(app, "--targets-max-cells", targets_max_cells,
                  "--targets, --fracture-targets: leave out the cases above this N", 10, 100000, false);
  numbers.add_int(app, "--repeats", repeats,
                  "--targets: the best of this many runs of each case (a case over 20 s runs once)",
                  1, 100, false);
  app.add_option("--baseline", baseline,
                 "--targets: also run each command with the qrl-stiffness and qrl-calibrate in this folder "
                 "(an earlier build), side by side");
  numbers.add_int(app, "--baseline-max-cells", baseline_max_cells,
                  "--baseline: leave out its cases above this N (an earlier build may need far more time and memory)",
                  10, 100000, false);
  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-bench",
                                                          qrl::internal::kSeeHelpRanges))
    return *stop;
  numbers.convert();
  const std::vector<std::string> solvers = qrl::internal::parse_bench_solvers(solvers_list);
  const std::vector<int> cells = qrl::internal::parse_bench_cells(cells_list, p);
  qrl::internal::check_file_options(app, {}, {"--csv"});
  if (targets && fracture_targets) throw qrl::InvalidInput("--targets conflicts with --fracture-targets: run one set at a time");
  if (targets || fracture_targets) {
    std::vector<qrl::internal::BenchTarget> cases;
    for (const auto& t : targets ? qrl::internal::performance_targets(targets_max_cells)
                                 : qrl::internal::fracture_targets(targets_max_cells))
      if (t.name.find(only) != std::string::npos) cases.push_back(t);
    if (cases.empty()) throw qrl::InvalidInput("--only '" + only + "': no case's name contains it");
    return run_targets(cases, baseline, baseline_max_cells, repeats, csv);
  }

  std::cout << "BLAS in use: " << qrl::internal::blas_in_use() << "\n";
  std::cout << fmt::format("k_dev {}, L_min {}, cg tol {:g}; with angles c_phi0 = {}\n", p.kdev, p.L_min, tol, p.c_phi0);
  qrl::internal::print_bench_header(std::cout);
  std::vector<double> angle_values;
  if (angles != "yes") angle_values.push_back(0.0);
  if (angles != "no") angle_values.push_back(p.c_phi0);
  auto lattice = [&](int n, double cphi0) {
    qrl::QrlParameters q = p;
    q.cells = n;
    q.c_phi0 = cphi0;
    return q;
  };
  // Every case is sized before the first one runs.
  for (const double cphi0 : angle_values)
    for (const int n : cells)
      for (const auto& solver : solvers) {
        const qrl::QrlParameters q = lattice(n, cphi0);
        qrl::validate(q);
        if (!qrl::internal::bench_case_skipped(n, solver, max_cholmod, max_slow))
          qrl::internal::require_memory(qrl::internal::bench_memory_case(q, solver),
                                        "N = " + std::to_string(n) + ", " + solver);
      }
  std::vector<qrl::internal::BenchRow> rows;
  for (const double cphi0 : angle_values)
    for (const int n : cells) {
      std::vector<std::string> here;
      for (const auto& solver : solvers)
        if (!qrl::internal::bench_case_skipped(n, solver, max_cholmod, max_slow)) here.push_back(solver);
      for (const auto& row : qrl::internal::run_bench_size(lattice(n, cphi0), here, tol)) {
        qrl::internal::print_bench_row(std::cout, row);
        std::cout.flush();
        rows.push_back(row);
      }
    }
  if (!csv.empty())
    qrl::internal::write_file_atomically(csv, [&](std::ostream& out) { qrl::internal::write_bench_csv(out, rows, p); });
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-bench", run, argc, argv); }
