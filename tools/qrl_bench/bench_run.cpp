#include "qrl_bench/bench_run.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <exception>
#include <sstream>
#include <stdexcept>

#include "app/child_process.hpp"

namespace qrl::internal {

namespace {

bool starts_with(const std::string& text, const char* prefix) { return text.rfind(prefix, 0) == 0; }

// The measurement as whitespace-separated numbers, read back by parse() in the same order.
std::string serialize(const BenchMeasurement& m) {
  const auto& r = m.result;
  std::ostringstream s;
  s.precision(17);
  s << m.particles << ' ' << m.bonds << ' ' << m.angles << ' ' << m.generate << ' ' << m.springs
    << ' ' << r.timings.assemble << ' ' << r.timings.analyse << ' ' << r.timings.factorize << ' '
    << r.timings.solve << ' ' << r.timings.born << ' ' << r.timings.total << ' '
    << r.diagnostics.hessian_nonzeros << ' ' << r.diagnostics.factor_nonzeros << ' '
    << r.diagnostics.factor_flops << ' ' << r.diagnostics.iterations << ' ' << r.diagnostics.residual;
  for (int i = 0; i < 36; ++i) s << ' ' << r.C(i / 6, i % 6);
  return s.str();
}

void parse(std::istream& in, BenchMeasurement& m) {
  auto& r = m.result;
  in >> m.particles >> m.bonds >> m.angles >> m.generate >> m.springs >> r.timings.assemble >>
      r.timings.analyse >> r.timings.factorize >> r.timings.solve >> r.timings.born >>
      r.timings.total >> r.diagnostics.hessian_nonzeros >> r.diagnostics.factor_nonzeros >>
      r.diagnostics.factor_flops >> r.diagnostics.iterations >> r.diagnostics.residual;
  for (int i = 0; i < 36; ++i) in >> r.C(i / 6, i % 6);
}

// In the child: measure, write "ok <numbers>" or "error <message>" to fd, and leave at once
// (_exit: no destructors or atexit handlers of the parent's state run twice).
[[noreturn]] void measure_in_child(int fd, const QrlParameters& lattice, const std::string& solver,
                                   double tol) {
  std::string msg;
  try {
    msg = "ok " + serialize(measure_bench_case(lattice, solver, tol));
  } catch (const std::exception& e) {
    msg = std::string("error ") + e.what();
  }
  const char* data = msg.c_str();
  size_t left = msg.size();
  while (left > 0) {
    const ssize_t w = write(fd, data, left);
    if (w <= 0) break;
    data += w;
    left -= static_cast<size_t>(w);
  }
  _exit(0);
}

}  // namespace

BenchRow run_bench_case(const QrlParameters& lattice, const std::string& solver, double tol) {
  BenchRow row;
  row.cells = lattice.cells;
  row.solver = solver;
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork_child();  // killed with this process (on a signal too)
  if (pid == 0) {
    close(fd[0]);
    measure_in_child(fd[1], lattice, solver, tol);
  }
  close(fd[1]);
  std::string msg;
  char buf[4096];
  ssize_t n;
  while ((n = read(fd[0], buf, sizeof buf)) > 0) msg.append(buf, static_cast<size_t>(n));
  close(fd[0]);
  rusage usage{};
  const int status = wait_child(pid, &usage);
  row.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  std::istringstream in(msg);
  std::string tag;
  in >> tag;
  if (tag != "ok") {
    row.failure = msg.empty() ? "child died (status " + std::to_string(status) + ")" : msg;
    return row;
  }
  parse(in, row.measured);
  return row;
}

std::vector<BenchRow> run_bench_size(const QrlParameters& lattice,
                                     const std::vector<std::string>& solvers, double tol) {
  std::vector<BenchRow> rows;
  for (const auto& solver : solvers) rows.push_back(run_bench_case(lattice, solver, tol));
  const BenchRow* ref = nullptr;
  for (const auto& r : rows)
    if (r.failure.empty() && starts_with(r.solver, "cholmod") && !ref) ref = &r;
  BenchRow fallback;
  if (!ref) {
    fallback = run_bench_case(lattice, "reference", tol);
    if (fallback.failure.empty()) ref = &fallback;
  }
  if (ref)
    for (auto& r : rows)
      if (r.failure.empty()) r.error = bench_relative_error(r.measured.result.C, ref->measured.result.C);
  return rows;
}

MemoryCase bench_memory_case(const QrlParameters& lattice, const std::string& solver) {
  StaticOptions o;
  o.solver = starts_with(solver, "cholmod") ? LinearSolver::cholmod : LinearSolver::cg;
  return lattice_memory_case(
      lattice, starts_with(solver, "dynamic-") ? StiffnessMethod::dynamic : StiffnessMethod::static_response, o, 1, 0);
}

}  // namespace qrl::internal
