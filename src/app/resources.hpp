#pragma once
// What a run will need in memory, against what the machine grants it, for the qrl tools: a run
// that cannot fit is refused before it starts (qrl::InvalidInput, exit code 2) with the estimate
// and what is available, instead of failing with std::bad_alloc after minutes or, under an
// address-space limit (ulimit -v), spinning forever in OpenBLAS's allocator. Also the tools'
// hard cap on --cells and their one wording of an out-of-memory failure.
#include <exception>
#include <string>

#include "qrl/lattice.hpp"
#include "qrl/network.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::internal {

// The largest --cells any tool takes: 4·200³ = 3.2e7 particles, ~2.2e11 bytes for a static
// solve by CG (estimate_memory), and at a_cut = 1.9 its ~1.3e9 Hessian blocks stay below the
// 2³¹ − 1 that the int block indices allow (N = 235 would not).
constexpr int kMaxCells = 200;
// What --cells (1..kMaxCells) must satisfy besides its range, as the tools' help and messages state it.
inline constexpr const char* kCellsCondition =
    "with N*sqrt(2) >= 2*acut, and the run's memory estimate within the machine's";

// One run's size: `concurrent` realizations of this size held at once.
struct MemoryCase {
  double particles = 0, bonds = 0, angles = 0;  // of one realization
  std::string method = "static";                // "static", "dynamic" or "nonlinear"
  StaticOptions solver;                         // static: which linear solver, as configured
  bool negative_stiffness = false;              // static automatic: CHOLMOD up to a larger size
  int concurrent = 1;                           // realizations held (and solved) at once
  int threads = 1;                              // threads in all: workers and OpenMP
  // --solver petsc (issue 17): the ranks the lattice is split over, those of them on this machine
  // (the estimate is for this machine), and the box side over the cutoff (the halo's share).
  int ranks = 1, ranks_here = 1;
  double side_over_cutoff = 0;
};

// A generated lattice: particles 4N³; bonds and angle springs per particle from the continuum
// density √2/d³ of the FCC (bonds (2√2π/3)·a_cut³ ≈ 20.3 at 1.9, measured 19.9; angle springs
// by integrating over triangles with all sides in (L_min, a_cut), 3.7 at L_min = 1.7, measured
// 3.7; 387 at L_min = 0, measured 342). `threads` as the tools' --threads (0: all cores);
// `realizations` solved in parallel for the static method, one after the other for the others.
MemoryCase lattice_memory_case(const QrlParameters& lattice, const std::string& method,
                               const StaticOptions& solver, int realizations, int threads);
// A network already in memory (e.g. read from a file), solved on `threads` threads (0: all).
MemoryCase network_memory_case(const Network& network, const std::string& method,
                               const StaticOptions& solver, int threads);

struct MemoryEstimate {
  double resident_bytes = 0;       // peak resident memory of the whole process
  double address_space_bytes = 0;  // what it will map in all (for RLIMIT_AS): resident, the
                                   // libraries, thread stacks, malloc arenas, BLAS buffers
  bool cholmod = false;            // the fine Hessian is factorised
  std::string route;               // e.g. "static, CHOLMOD"
};

// Calibrated against measured peak resident memory (ru_maxrss): qrl-stiffness --threads 1 at
// N = 4, 6, 8 with either solver, angle springs and a_cut = 3, and the rows of data/bench.csv
// and data/bench_large.csv (N = 5 … 60, CG, CHOLMOD, dynamic), and --solver petsc on 1, 2 and 3
// ranks at N = 20 … 60 (README, "Beyond one machine"); within about −5 % … +60 % of each
// (tests/app/memory_estimate_test.cpp).
MemoryEstimate estimate_memory(const MemoryCase& c);

struct MemoryAvailable {
  double resident_bytes = 0;       // physical memory, or a smaller cgroup limit
  std::string resident_source;     // "physical memory" or "cgroup memory limit"
  double address_space_bytes = 0;  // RLIMIT_AS (soft) less what is mapped now; +inf if unlimited
};
MemoryAvailable memory_available();

// Throws qrl::InvalidInput ("<what> needs ~X GB …, Y GB available (…)") when the estimate exceeds
// what is available, or when the Hessian would outgrow its int indices. what: e.g. "N = 20".
void require_memory(const MemoryCase& c, const std::string& what);

// "out of memory (<e.what()>; peak resident …, … available)": the tools' message for a
// std::bad_alloc (qrl::OutOfMemory included), exit code 1.
std::string out_of_memory_message(const std::exception& e);

}  // namespace qrl::internal
