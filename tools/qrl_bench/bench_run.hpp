#pragma once
// qrl-bench's cases, each measured in a child process of its own (fork_child), so that its peak
// resident memory is its own and a case that crashes or runs out of memory fails alone. The
// child runs studies/benchmark.hpp's measure_bench_case and sends the measurement back through a
// pipe as text (numbers with 17 significant digits: read back exactly).
#include <string>
#include <vector>

#include "app/resources.hpp"
#include "qrl/lattice.hpp"
#include "studies/benchmark.hpp"

namespace qrl::internal {

struct BenchRow {
  int cells = 0;
  std::string solver;        // the route's name (studies/benchmark.hpp)
  BenchMeasurement measured;
  double peak_mb = 0;        // the child's peak resident memory (ru_maxrss), MiB
  double error = 0;          // bench_relative_error against the size's reference; 0 without one
  std::string failure;       // "" when it ran; else the exception's message ("error <what>"), or
                             // "child died (status <waitpid status>)"
};

// One case (realization 0 of `lattice`, route `solver`, CG tolerance tol) in a child process.
BenchRow run_bench_case(const QrlParameters& lattice, const std::string& solver, double tol);

// The cases of one lattice size, one after the other, each row's error against the size's most
// exact result: the first successful CHOLMOD row, else an extra "reference" case (two-level CG at
// 1e-13; without it, when that fails too, every error stays 0).
std::vector<BenchRow> run_bench_size(const QrlParameters& lattice,
                                     const std::vector<std::string>& solvers, double tol);

// One case's memory, for the check before the first case runs (cg-ic is sized as CG: it takes
// about 3x less than that).
MemoryCase bench_memory_case(const QrlParameters& lattice, const std::string& solver);

}  // namespace qrl::internal
