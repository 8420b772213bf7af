// qrl-bench: every route to C side by side, for several lattice sizes, each case in a child
// process so that its peak resident memory is its own: static with CHOLMOD (METIS or AMD
// ordering), static with block CG (two-level, block-Jacobi or Jacobi preconditioner), CG with
// Eigen's incomplete Cholesky (one column at a time), and the paper's dynamic relaxation (central
// differences, stopped at 1e-6 or 1e-8). Prints a table and optionally writes CSV. Not a test: it
// measures. The error of each row is the largest relative error of C11, C12, C44 against the most
// exact result of its size (CHOLMOD if it ran, else two-level CG at tolerance 1e-13).
//
//   qrl-bench --cells 5,10,20,30,40,60 --angles both --csv data/bench.csv
#include <CLI/CLI.hpp>
#include <dlfcn.h>
#include <fmt/format.h>
#include <link.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/IterativeLinearSolvers>

#include "app/atomic_file.hpp"
#include "app/blas_startup.hpp"
#include "app/child_process.hpp"
#include "app/cli_numbers.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/tool_main.hpp"
#include "mechanics/linear_response.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Row {
  int cells = 0;
  std::string solver;
  int particles = 0;
  long bonds = 0, angles = 0;
  double generate = 0, springs = 0;
  qrl::StiffnessResult result;
  double peak_mb = 0;
  double error = 0;  // max|C − C_ref| / max|C_ref|
  std::string failure;
};

// The shared libraries of this process whose name mentions BLAS, and OpenBLAS's own description
// when it is loaded.
std::string blas_in_use() {
  std::set<std::string> names;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        const std::string name = info->dlpi_name ? info->dlpi_name : "";
        if (name.find("blas") != std::string::npos)
          static_cast<std::set<std::string>*>(data)->insert(name);
        return 0;
      },
      &names);
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  using Config = const char* (*)();
  if (auto config = reinterpret_cast<Config>(dlsym(RTLD_DEFAULT, "openblas_get_config")))
    out += std::string(" [") + config() + "]";
  return out.empty() ? "none found" : out;
}

// CG with Eigen's incomplete Cholesky, column by column (the classic scalar route, for
// comparison): fills the same fields static_stiffness does that the table shows.
qrl::StiffnessResult incomplete_cholesky_cg(const qrl::Network& net, double tol) {
  const auto t0 = Clock::now();
  const auto system = qrl::internal::make_spring_system(net);
  const auto strain = qrl::internal::assemble_strain_response(system);
  const Eigen::SparseMatrix<double> upper = qrl::internal::assemble_hessian_blocks(system, 0).upper();
  const Eigen::SparseMatrix<double> H = upper.selfadjointView<Eigen::Upper>();
  qrl::StiffnessResult r;
  r.timings.assemble = std::chrono::duration<double>(Clock::now() - t0).count();
  auto t = Clock::now();
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                           Eigen::IncompleteCholesky<double>> cg;
  cg.setTolerance(tol);
  cg.compute(H);
  r.timings.analyse = std::chrono::duration<double>(Clock::now() - t).count();
  t = Clock::now();
  const Eigen::MatrixXd xi = strain.xi.bottomRows(H.rows());
  Eigen::MatrixXd U(xi.rows(), 6);
  for (int j = 0; j < 6; ++j) {
    U.col(j) = cg.solve(xi.col(j));
    r.diagnostics.iterations += static_cast<int>(cg.iterations());
  }
  const Eigen::MatrixXd HU = H * U;
  r.timings.solve = std::chrono::duration<double>(Clock::now() - t).count();
  r.diagnostics.hessian_nonzeros = H.nonZeros();
  r.diagnostics.residual = (HU - xi).norm() / xi.norm();
  r.C = (strain.born - (2.0 * xi.transpose() * U - U.transpose() * HU)) / net.volume();
  r.C = 0.5 * (r.C + r.C.transpose()).eval();
  r.timings.total = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

// The paper's dynamic relaxation with central differences (error O(ε²) ≈ 5e-9 at ε = 1e-4),
// stopped when the stress changes by less than `tol` per 1000 steps.
qrl::StiffnessResult dynamic(const qrl::Network& net, const qrl::QrlParameters& p, double tol) {
  qrl::DynamicOptions o;
  o.central_differences = true;
  o.tolerance = tol;
  o.bond_stiffness = p.c_L;
  o.dmin_over_d = 1.0 - p.kdev;
  const qrl::DynamicResult d = qrl::dynamic_stiffness(net, o);
  qrl::StiffnessResult r;
  r.C = d.C;
  r.timings.solve = d.wall_seconds;
  r.timings.total = d.wall_seconds;
  r.diagnostics.iterations = static_cast<int>(d.total_steps);
  return r;
}

// Runs in the child: everything for one case, serialized as whitespace-separated numbers.
std::string measure(const qrl::QrlParameters& p, const std::string& solver, double tol) {
  auto t = Clock::now();
  const auto sites = qrl::quasi_random_sites(p, 0);
  const double generate = std::chrono::duration<double>(Clock::now() - t).count();
  t = Clock::now();
  const qrl::Network net = qrl::connect_springs(qrl::lattice_box(p), sites, qrl::spring_rules(p));
  const double springs = std::chrono::duration<double>(Clock::now() - t).count();
  qrl::StiffnessResult r;
  if (solver == "cg-ic") {
    r = incomplete_cholesky_cg(net, tol);
  } else if (solver.rfind("dynamic-", 0) == 0) {
    r = dynamic(net, p, std::stod(solver.substr(8)));
  } else {
    qrl::StaticOptions o;
    o.cg_tolerance = tol;
    if (solver == "reference") o.cg_tolerance = 1e-13;
    o.solver = solver.rfind("cholmod", 0) == 0 ? qrl::LinearSolver::cholmod : qrl::LinearSolver::cg;
    o.ordering = solver == "cholmod-amd" ? qrl::Ordering::amd : qrl::Ordering::metis;
    if (solver == "cg-block-jacobi") o.cg_preconditioner = qrl::CgPreconditioner::block_jacobi;
    if (solver == "cg-jacobi") o.cg_preconditioner = qrl::CgPreconditioner::jacobi;
    r = qrl::static_stiffness(net, o);
  }
  std::ostringstream s;
  s.precision(17);
  s << net.particle_count() << ' ' << net.bonds().size() << ' ' << net.angles().size() << ' '
    << generate << ' ' << springs << ' ' << r.timings.assemble << ' ' << r.timings.analyse << ' '
    << r.timings.factorize << ' ' << r.timings.solve << ' ' << r.timings.born << ' '
    << r.timings.total << ' ' << r.diagnostics.hessian_nonzeros << ' '
    << r.diagnostics.factor_nonzeros << ' ' << r.diagnostics.factor_flops << ' '
    << r.diagnostics.iterations << ' ' << r.diagnostics.residual;
  for (int i = 0; i < 36; ++i) s << ' ' << r.C(i / 6, i % 6);
  return s.str();
}

// The paper's quantities from a C: C11 = C_11, C12 = mean(C_21, C_31), C44 = C_66 (what the
// dynamic load cases measure).
Eigen::Vector3d paper_constants(const qrl::Matrix6d& C) {
  return {C(0, 0), 0.5 * (C(1, 0) + C(2, 0)), C(5, 5)};
}

Row run_case(const qrl::QrlParameters& p, const std::string& solver, double tol) {
  Row row;
  row.cells = p.cells;
  row.solver = solver;
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = qrl::internal::fork_child();  // killed with this process (on a signal too)
  if (pid == 0) {
    close(fd[0]);
    std::string msg;
    try {
      msg = "ok " + measure(p, solver, tol);
    } catch (const std::exception& e) {
      msg = std::string("error ") + e.what();
    }
    const char* data = msg.c_str();
    size_t left = msg.size();
    while (left > 0) {
      const ssize_t w = write(fd[1], data, left);
      if (w <= 0) break;
      data += w;
      left -= static_cast<size_t>(w);
    }
    _exit(0);
  }
  close(fd[1]);
  std::string msg;
  char buf[4096];
  ssize_t n;
  while ((n = read(fd[0], buf, sizeof buf)) > 0) msg.append(buf, static_cast<size_t>(n));
  close(fd[0]);
  rusage usage{};
  const int status = qrl::internal::wait_child(pid, &usage);
  row.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  std::istringstream in(msg);
  std::string tag;
  in >> tag;
  if (tag != "ok") {
    row.failure = msg.empty() ? "child died (status " + std::to_string(status) + ")" : msg;
    return row;
  }
  auto& r = row.result;
  in >> row.particles >> row.bonds >> row.angles >> row.generate >> row.springs >>
      r.timings.assemble >> r.timings.analyse >> r.timings.factorize >> r.timings.solve >>
      r.timings.born >> r.timings.total >> r.diagnostics.hessian_nonzeros >>
      r.diagnostics.factor_nonzeros >> r.diagnostics.factor_flops >> r.diagnostics.iterations >>
      r.diagnostics.residual;
  for (int i = 0; i < 36; ++i) in >> r.C(i / 6, i % 6);
  return row;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  if (!s.empty() && s.back() == ',') out.emplace_back();
  return out;
}

// --solvers: each name known, dynamic-<tol> with 0 < tol < 1.
std::vector<std::string> parse_solvers(const std::string& list) {
  const std::set<std::string> known = {"cholmod-metis",   "cholmod-amd", "cg-two-level",
                                       "cg-block-jacobi", "cg-jacobi",   "cg-ic"};
  const std::string allowed =
      "comma-separated cholmod-metis, cholmod-amd, cg-two-level, cg-block-jacobi, cg-jacobi, "
      "cg-ic, dynamic-<tol> with 0 < tol < 1";
  std::vector<std::string> out;
  for (const auto& name : split(list)) {
    if (name.rfind("dynamic-", 0) == 0) {
      const double tol = qrl::internal::parse_real("--solvers", name.substr(8), allowed);
      if (!(tol > 0 && tol < 1))
        throw qrl::InvalidInput("--solvers = '" + name + "' is out of range: allowed is " + allowed);
    } else if (known.count(name) == 0) {
      throw qrl::InvalidInput("--solvers = '" + name + "' is not a solver: allowed is " + allowed);
    }
    out.push_back(name);
  }
  if (out.empty()) throw qrl::InvalidInput("--solvers is empty: allowed is " + allowed);
  return out;
}

// --cells: integers, each lattice valid (N*sqrt(2) >= 2*acut) with and without angle springs.
std::vector<int> parse_cells(const std::string& list, const qrl::QrlParameters& p) {
  const std::string allowed = std::string("comma-separated ") + qrl::internal::kCellsAllowed;
  std::vector<int> out;
  for (const auto& text : split(list)) {
    const long long n = qrl::internal::parse_integer("--cells", text, allowed);
    if (n < 1 || n > qrl::internal::kMaxCells)
      throw qrl::InvalidInput("--cells = '" + text + "' is out of range: allowed is " + allowed);
    for (const double cphi0 : {0.0, p.c_phi0}) {
      qrl::QrlParameters q = p;
      q.cells = static_cast<int>(n);
      q.c_phi0 = cphi0;
      try {
        qrl::validate(q);
      } catch (const qrl::InvalidInput& e) {
        throw qrl::InvalidInput("--cells = '" + text + "': " + e.what());
      }
    }
    out.push_back(static_cast<int>(n));
  }
  if (out.empty()) throw qrl::InvalidInput("--cells is empty: allowed is " + allowed);
  return out;
}

// The memory of one case, for the up-front check (cg-ic is sized as CG: ~3x less than it takes).
qrl::internal::MemoryCase memory_case(const qrl::QrlParameters& p, const std::string& solver) {
  qrl::StaticOptions o;
  o.solver = solver.rfind("cholmod", 0) == 0 ? qrl::LinearSolver::cholmod : qrl::LinearSolver::cg;
  return qrl::internal::lattice_memory_case(p, solver.rfind("dynamic-", 0) == 0 ? "dynamic" : "static",
                                            o, 1, 0);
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
  app.add_option("--cells", cells_list, "comma-separated N, each an integer >= 1 with N*sqrt(2) >= 2*acut")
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
                  "integer >= 0", 0, 100000, false);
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
                  "integer >= 0", 0, 100000, false);
  app.add_option("--csv", csv, "write the rows as CSV");
  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-bench",
                                                          qrl::internal::kSeeHelpRanges))
    return *stop;
  numbers.convert();
  const std::vector<std::string> solvers = parse_solvers(solvers_list);
  const std::vector<int> cells = parse_cells(cells_list, p);
  qrl::internal::check_file_options(app, {}, {"--csv"});

  std::cout << "BLAS in use: " << blas_in_use() << "\n";
  std::cout << fmt::format("k_dev {}, L_min {}, cg tol {:g}; with angles c_phi0 = {}\n", p.kdev, p.L_min, tol, p.c_phi0);
  std::cout << fmt::format("{:>3} {:>15} {:>7} {:>8} {:>8} {:>9} {:>10} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7} {:>6} {:>6} {:>8} {:>8} {:>9}\n",
                           "N", "method", "parts", "bonds", "angles", "nnz(H)", "nnz(L)", "gen", "spr",
                           "asm", "analyse", "factor", "solve", "born", "iters", "total_s", "peak_MB", "rel_err");
  std::vector<Row> rows;
  std::vector<double> angle_values;
  if (angles != "yes") angle_values.push_back(0.0);
  if (angles != "no") angle_values.push_back(p.c_phi0);
  auto skipped = [&](const qrl::QrlParameters& q, const std::string& solver) {
    const bool cholmod = solver.rfind("cholmod", 0) == 0;
    return (cholmod && q.cells > max_cholmod) ||
           (!cholmod && solver != "cg-two-level" && q.cells > max_slow);
  };
  // Every case is sized before the first one runs.
  for (const double cphi0 : angle_values)
    for (const int n : cells)
      for (const auto& solver : solvers) {
        qrl::QrlParameters q = p;
        q.cells = n;
        q.c_phi0 = cphi0;
        qrl::validate(q);
        if (!skipped(q, solver))
          qrl::internal::require_memory(memory_case(q, solver), "N = " + std::to_string(n) + ", " + solver);
      }
  for (const double cphi0 : angle_values) {
    for (const int n : cells) {
      qrl::QrlParameters q = p;
      q.cells = n;
      q.c_phi0 = cphi0;
      std::vector<Row> here;
      for (const auto& solver : solvers) {
        if (skipped(q, solver)) continue;
        here.push_back(run_case(q, solver, tol));
      }
      // The reference: the first successful CHOLMOD result, else two-level CG at 1e-13.
      const Row* ref = nullptr;
      for (const auto& r : here)
        if (r.failure.empty() && r.solver.rfind("cholmod", 0) == 0 && !ref) ref = &r;
      Row fallback;
      if (!ref) {
        fallback = run_case(q, "reference", tol);
        if (fallback.failure.empty()) ref = &fallback;
      }
      for (auto& r : here) {
        if (!r.failure.empty()) {
          std::cout << fmt::format("{:>3} {:>15} failed: {}\n", r.cells, r.solver, r.failure);
          continue;
        }
        if (ref) {
          const Eigen::Vector3d a = paper_constants(r.result.C), b = paper_constants(ref->result.C);
          r.error = (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
        }
        const auto& t = r.result.timings;
        const double total = r.generate + r.springs + t.total;
        std::cout << fmt::format("{:>3} {:>15} {:>7} {:>8} {:>8} {:>9} {:>10} {:>6.3f} {:>6.3f} {:>6.3f} {:>7.3f} {:>7.2f} {:>7.2f} {:>6.3f} {:>6} {:>8.2f} {:>8.0f} {:>9.1e}\n",
                                 r.cells, r.solver, r.particles, r.bonds, r.angles,
                                 r.result.diagnostics.hessian_nonzeros, r.result.diagnostics.factor_nonzeros,
                                 r.generate, r.springs, t.assemble, t.analyse, t.factorize, t.solve, t.born,
                                 r.result.diagnostics.iterations, total, r.peak_mb, r.error);
        std::cout.flush();
        rows.push_back(r);
      }
    }
  }
  if (!csv.empty()) {
    qrl::internal::write_file_atomically(csv, [&](std::ostream& out) {
      out << "cells,method,kdev,cphi0,lmin,particles,bonds,angles,hessian_nnz,factor_nnz,factor_flops,"
             "generate_s,springs_s,assemble_s,analyse_s,factorize_s,solve_s,born_s,total_s,"
             "iterations_or_steps,residual,peak_mb,rel_error_C11_C12_C44\n";
      for (const auto& r : rows) {
        const auto& t = r.result.timings;
        const auto& d = r.result.diagnostics;
        out << fmt::format("{},{},{},{},{},{},{},{},{},{},{:g},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{},{:.3e},{:.1f},{:.3e}\n",
                           r.cells, r.solver, p.kdev, r.angles > 0 ? p.c_phi0 : 0.0, p.L_min, r.particles, r.bonds, r.angles,
                           d.hessian_nonzeros, d.factor_nonzeros, d.factor_flops, r.generate, r.springs,
                           t.assemble, t.analyse, t.factorize, t.solve, t.born,
                           r.generate + r.springs + t.total, d.iterations, d.residual, r.peak_mb, r.error);
      }
    });
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-bench", run, argc, argv); }
