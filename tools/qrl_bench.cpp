// qrl-bench: the static solver stage by stage, side by side for several lattice sizes and linear
// solvers, each case in a child process so that its peak resident memory is its own. Prints a
// table and optionally writes CSV. Not a test: it measures.
//
//   qrl-bench --cells 5,10,15,20 --solvers cholmod-metis,cholmod-amd,cg --csv data/bench.csv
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

#include "io/atomic_file.hpp"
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

// Runs in the child: everything for one case, serialized as whitespace-separated numbers.
std::string measure(const qrl::QrlParameters& p, const std::string& solver, double tol) {
  auto t = Clock::now();
  const auto sites = qrl::quasi_random_sites(p, 0);
  const double generate = std::chrono::duration<double>(Clock::now() - t).count();
  t = Clock::now();
  const qrl::Network net = qrl::connect_springs(qrl::lattice_box(p), sites, qrl::spring_rules(p));
  const double springs = std::chrono::duration<double>(Clock::now() - t).count();
  qrl::StaticOptions o;
  o.cg_tolerance = tol;
  o.solver = solver == "cg" ? qrl::LinearSolver::cg : qrl::LinearSolver::cholmod;
  o.ordering = solver == "cholmod-amd" ? "amd" : "metis";
  const qrl::StiffnessResult r = qrl::static_stiffness(net, o);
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

Row run_case(const qrl::QrlParameters& p, const std::string& solver, double tol) {
  Row row;
  row.cells = p.cells;
  row.solver = solver;
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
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
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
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
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string cells_list = "5,10,15,20", solvers_list = "cholmod-metis,cholmod-amd,cg", csv;
  qrl::QrlParameters p;
  double tol = 1e-6;
  int max_cholmod = 20;
  CLI::App app{"qrl-bench: static solver stages side by side (each case in its own process)"};
  app.add_option("--cells", cells_list, "comma-separated N")->capture_default_str();
  app.add_option("--solvers", solvers_list, "comma-separated: cholmod-metis, cholmod-amd, cg")
      ->capture_default_str();
  app.add_option("--kdev", p.kdev)->capture_default_str();
  app.add_option("--cphi0", p.c_phi0, "in units of cL*d^2")->capture_default_str();
  app.add_option("--lmin", p.L_min, "in units of d")->capture_default_str();
  app.add_option("--cg-tol", tol)->capture_default_str();
  app.add_option("--max-cholmod-cells", max_cholmod, "skip CHOLMOD above this N")->capture_default_str();
  app.add_option("--csv", csv, "write the rows as CSV");
  CLI11_PARSE(app, argc, argv);

  std::cout << "BLAS in use: " << blas_in_use() << "\n";
  std::cout << fmt::format("k_dev {}, c_phi0 {}, L_min {}, cg tol {:g}\n", p.kdev, p.c_phi0, p.L_min, tol);
  std::cout << fmt::format("{:>3} {:>13} {:>7} {:>8} {:>8} {:>9} {:>10} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7} {:>6} {:>5} {:>8} {:>8} {:>9}\n",
                           "N", "solver", "parts", "bonds", "angles", "nnz(H)", "nnz(L)", "gen", "spr",
                           "asm", "analyse", "factor", "solve", "born", "iters", "total_s", "peak_MB", "rel_err");
  std::vector<Row> rows;
  for (const auto& cs : split(cells_list)) {
    p.cells = std::stoi(cs);
    std::vector<Row> here;
    for (const auto& solver : split(solvers_list)) {
      if (solver != "cg" && p.cells > max_cholmod) continue;
      here.push_back(run_case(p, solver, tol));
    }
    // The reference: the first successful CHOLMOD result, else the first successful row.
    const Row* ref = nullptr;
    for (const auto& r : here)
      if (r.failure.empty() && r.solver != "cg" && !ref) ref = &r;
    for (const auto& r : here)
      if (r.failure.empty() && !ref) ref = &r;
    for (auto& r : here) {
      if (!r.failure.empty()) {
        std::cout << fmt::format("{:>3} {:>13} failed: {}\n", r.cells, r.solver, r.failure);
        continue;
      }
      r.error = ref ? (r.result.C - ref->result.C).cwiseAbs().maxCoeff() / ref->result.C.cwiseAbs().maxCoeff() : 0;
      const auto& t = r.result.timings;
      const double total = r.generate + r.springs + t.total;
      std::cout << fmt::format("{:>3} {:>13} {:>7} {:>8} {:>8} {:>9} {:>10} {:>6.3f} {:>6.3f} {:>6.3f} {:>7.3f} {:>7.2f} {:>7.2f} {:>6.3f} {:>5} {:>8.2f} {:>8.0f} {:>9.1e}\n",
                               r.cells, r.solver, r.particles, r.bonds, r.angles,
                               r.result.diagnostics.hessian_nonzeros, r.result.diagnostics.factor_nonzeros,
                               r.generate, r.springs, t.assemble, t.analyse, t.factorize, t.solve, t.born,
                               r.result.diagnostics.iterations, total, r.peak_mb, r.error);
      std::cout.flush();
      rows.push_back(r);
    }
  }
  if (!csv.empty()) {
    qrl::internal::write_file_atomically(csv, [&](std::ostream& out) {
      out << "cells,solver,kdev,cphi0,lmin,particles,bonds,angles,hessian_nnz,factor_nnz,factor_flops,"
             "generate_s,springs_s,assemble_s,analyse_s,factorize_s,solve_s,born_s,total_s,"
             "iterations,residual,peak_mb,rel_error_C\n";
      for (const auto& r : rows) {
        const auto& t = r.result.timings;
        const auto& d = r.result.diagnostics;
        out << fmt::format("{},{},{},{},{},{},{},{},{},{},{:g},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{},{:.3e},{:.1f},{:.3e}\n",
                           r.cells, r.solver, p.kdev, p.c_phi0, p.L_min, r.particles, r.bonds, r.angles,
                           d.hessian_nonzeros, d.factor_nonzeros, d.factor_flops, r.generate, r.springs,
                           t.assemble, t.analyse, t.factorize, t.solve, t.born,
                           r.generate + r.springs + t.total, d.iterations, d.residual, r.peak_mb, r.error);
      }
    });
  }
  return 0;
}
