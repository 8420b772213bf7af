#include "qrl_bench/bench_table.hpp"

#include <dlfcn.h>
#include <fmt/format.h>
#include <link.h>

#include <algorithm>
#include <ostream>
#include <set>

#include "app/cli_numbers.hpp"
#include "app/resources.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

std::vector<std::string> parse_bench_solvers(const std::string& list) {
  const std::vector<std::string>& known = bench_solver_names();
  const std::string allowed =
      "comma-separated cholmod-metis, cholmod-amd, cg-two-level, cg-block-jacobi, cg-jacobi, "
      "cg-ic, dynamic-<tol> with 0 < tol < 1";
  std::vector<std::string> out;
  for (const auto& name : split_list(list, ',')) {
    if (name.rfind("dynamic-", 0) == 0) {
      const double tol = parse_real("--solvers", name.substr(8), allowed);
      if (!(tol > 0 && tol < 1))
        throw InvalidInput("--solvers = '" + name + "' is out of range: allowed is " + allowed);
    } else if (std::find(known.begin(), known.end(), name) == known.end()) {
      throw InvalidInput("--solvers = '" + name + "' is not a solver: allowed is " + allowed);
    }
    out.push_back(name);
  }
  if (out.empty()) throw InvalidInput("--solvers is empty: allowed is " + allowed);
  return out;
}

std::vector<int> parse_bench_cells(const std::string& list, const QrlParameters& lattice) {
  const std::string allowed = "comma-separated " + integer_range_text(1, kMaxCells) + " " + kCellsCondition;
  std::vector<int> out;
  for (const auto& text : split_list(list, ',')) {
    const long long n = parse_integer("--cells", text, allowed);
    if (n < 1 || n > kMaxCells)
      throw InvalidInput("--cells = '" + text + "' is out of range: allowed is " + allowed);
    for (const double cphi0 : {0.0, lattice.c_phi0}) {
      QrlParameters q = lattice;
      q.cells = static_cast<int>(n);
      q.c_phi0 = cphi0;
      try {
        validate(q);
      } catch (const InvalidInput& e) {
        throw InvalidInput("--cells = '" + text + "': " + e.what());
      }
    }
    out.push_back(static_cast<int>(n));
  }
  if (out.empty()) throw InvalidInput("--cells is empty: allowed is " + allowed);
  return out;
}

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

void print_bench_header(std::ostream& out) {
  out << fmt::format("{:>3} {:>15} {:>7} {:>8} {:>8} {:>9} {:>10} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7} {:>6} {:>6} {:>8} {:>8} {:>9}\n",
                     "N", "method", "parts", "bonds", "angles", "nnz(H)", "nnz(L)", "gen", "spr",
                     "asm", "analyse", "factor", "solve", "born", "iters", "total_s", "peak_MB", "rel_err");
}

void print_bench_row(std::ostream& out, const BenchRow& r) {
  if (!r.failure.empty()) {
    out << fmt::format("{:>3} {:>15} failed: {}\n", r.cells, r.solver, r.failure);
    return;
  }
  const auto& m = r.measured;
  const auto& t = m.result.timings;
  const double total = m.generate + m.springs + t.total;
  out << fmt::format("{:>3} {:>15} {:>7} {:>8} {:>8} {:>9} {:>10} {:>6.3f} {:>6.3f} {:>6.3f} {:>7.3f} {:>7.2f} {:>7.2f} {:>6.3f} {:>6} {:>8.2f} {:>8.0f} {:>9.1e}\n",
                     r.cells, r.solver, m.particles, m.bonds, m.angles,
                     m.result.diagnostics.hessian_nonzeros, m.result.diagnostics.factor_nonzeros,
                     m.generate, m.springs, t.assemble, t.analyse, t.factorize, t.solve, t.born,
                     m.result.diagnostics.iterations, total, r.peak_mb, r.error);
}

void write_bench_csv(std::ostream& out, const std::vector<BenchRow>& rows, const QrlParameters& p) {
  out << "cells,method,kdev,cphi0,lmin,particles,bonds,angles,hessian_nnz,factor_nnz,factor_flops,"
         "generate_s,springs_s,assemble_s,analyse_s,factorize_s,solve_s,born_s,total_s,"
         "iterations_or_steps,residual,peak_mb,rel_error_C11_C12_C44\n";
  for (const auto& r : rows) {
    if (!r.failure.empty()) continue;
    const auto& m = r.measured;
    const auto& t = m.result.timings;
    const auto& d = m.result.diagnostics;
    out << fmt::format("{},{},{},{},{},{},{},{},{},{},{:g},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{},{:.3e},{:.1f},{:.3e}\n",
                       r.cells, r.solver, p.kdev, m.angles > 0 ? p.c_phi0 : 0.0, p.L_min, m.particles, m.bonds, m.angles,
                       d.hessian_nonzeros, d.factor_nonzeros, d.factor_flops, m.generate, m.springs,
                       t.assemble, t.analyse, t.factorize, t.solve, t.born,
                       m.generate + m.springs + t.total, d.iterations, d.residual, r.peak_mb, r.error);
  }
}

}  // namespace qrl::internal
