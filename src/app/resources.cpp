#include "app/resources.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <thread>

#include "parallel/ranks.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"

namespace qrl::internal {

namespace {

constexpr double kMiB = 1048576.0;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The process before any lattice: code, libraries, CLI and I/O (measured 10–12 MB at N = 4).
constexpr double kBaseResident = 10 * kMiB;
// Static solve by block CG (two-level), per particle, bond and angle spring: positions, the
// spring system, the Hessian's 3×3 blocks (two per bond and one per particle, 76 bytes each),
// Ξ and the CG vectors (6 columns × ~10 vectors × 3 doubles per particle), the coarse factor.
// Fitted to two-level CG at N = 4 … 60 (data/bench*.csv: 6.5 KB per particle at 19.9 bonds per
// particle) and a_cut = 3 at N = 6 (+218 bytes per extra bond).
constexpr double kStaticPerParticle = 2150, kStaticPerBond = 230, kStaticPerAngle = 140;
// CHOLMOD on the fine Hessian, on top: its factor has ~70·P^1.5 entries at 20 bonds per particle
// (measured 53–69 at P = 256 … 32 000; for a 3D graph the separators grow as a_cut², i.e. as
// (bonds per particle)^(2/3)), each ~18 bytes with the supernodal workspace (measured 15–22),
// plus the part of the BLAS buffer it touches.
constexpr double kFactorEntriesPerP15 = 70, kBytesPerFactorEntry = 18, kCholmodFixed = 6 * kMiB;
constexpr double kReferenceBondsPerParticle = 20.3;
// Dynamic relaxation: positions, velocities, forces and the springs (52 MB at N = 20).
constexpr double kDynamicPerParticle = 600, kDynamicPerBond = 40, kDynamicPerAngle = 110;
// --solver petsc, per rank (issue 17): PETSc's AIJ matrix (9 entries and their column indices per
// block, against CG's 3 doubles per bond block), its multigrid hierarchy and the transient block
// copy of H make one rank 1.13 times the CG estimate (6066 MiB at N = 60 against 5356); on P ≥ 2
// ranks each holds 1/P of that, times the halo (1 + 2·a_cut·P/L), times 1.23 for the entries it
// sends to other ranks (fitted to P = 2 at N = 40 and 60 and P = 3 at N = 40: within 5 %), plus
// 32 bytes per site of the whole lattice (the replayed sites, their owner and block row), plus
// 40 MiB per rank for PETSc's ~100 shared libraries and its start (fitted to N = 20, where they
// are a seventh of the peak).
constexpr double kPetscOverCg = 1.13, kPetscShared = 1.23, kPetscPerSite = 32, kPetscFixed = 40 * kMiB;
// The address space that loading qrl_petsc.so and PetscInitialize (MPI's start included where no
// launcher started it) add to a tool's: measured 226 MiB (peak VmSize of qrl-stiffness --cells 3
// --solver petsc, 472 MiB, less that of the estimate's other terms).
constexpr double kPetscMapped = 240 * kMiB;
// Address space beyond the resident pages: OpenBLAS's buffer per thread that calls BLAS (see
// linalg/cholmod_factor.cpp), glibc's malloc arena per worker thread (HEAP_MAX_SIZE, 64 MiB on
// 64-bit), and room for vectors whose capacity outgrows their size.
constexpr double kBlasBuffer = 128 * kMiB + 4096, kMallocArena = 64 * kMiB;
constexpr double kUntouchedShare = 0.25;

double bonds_per_particle(double a_cut) {
  const double density = std::sqrt(2.0);  // FCC particles per d³
  return 0.5 * density * (4.0 * M_PI / 3.0) * a_cut * a_cut * a_cut;
}

// ½ρ² ∫∫ d³r₁ d³r₂ over arms r₁, r₂ and third side |r₁ − r₂| all in (lmin, a): the angle springs
// (one per triangle corner) per particle. A midpoint rule in r₁, r₂; the angle integral exactly.
double angles_per_particle(double a, double lmin) {
  if (!(lmin < a)) return 0.0;
  constexpr int n = 96;
  const double density = std::sqrt(2.0), h = (a - lmin) / n;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double r1 = lmin + (i + 0.5) * h;
    for (int j = 0; j < n; ++j) {
      const double r2 = lmin + (j + 0.5) * h;
      const double lo = (r1 * r1 + r2 * r2 - a * a) / (2 * r1 * r2);
      const double hi = (r1 * r1 + r2 * r2 - lmin * lmin) / (2 * r1 * r2);
      const double cosines = std::max(0.0, std::min(hi, 1.0) - std::max(lo, -1.0));
      sum += 4 * M_PI * r1 * r1 * 2 * M_PI * r2 * r2 * cosines * h * h;
    }
  }
  return 0.5 * density * density * sum;
}

int hardware_threads() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

// CHOLMOD on the fine Hessian, as static_stiffness decides it.
bool factorises_fine_hessian(const MemoryCase& c) {
  if (c.method != "static") return false;
  const double unknowns = 3 * c.particles - 3;
  switch (c.solver.solver) {
    case LinearSolver::cholmod: return true;
    case LinearSolver::cg: return false;
    case LinearSolver::petsc: return false;
    case LinearSolver::automatic:
      return unknowns < static_cast<double>(c.solver.cg_min_unknowns) ||
             (c.negative_stiffness &&
              unknowns <= static_cast<double>(c.solver.cholmod_max_unknowns_negative));
  }
  return false;
}

double mapped_now() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0;
  if (!(statm >> pages)) return 0;
  return pages * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

double thread_stack() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_STACK, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return 32 * kMiB;
  return static_cast<double>(limit.rlim_cur);
}

// A cgroup (v2, then v1) memory limit, +inf if none.
double cgroup_limit() {
  for (const char* path : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(path);
    double bytes = 0;
    if (in >> bytes && bytes > 0) return bytes;
  }
  return kInfinity;
}

std::string amount(double bytes) {
  char buf[32];
  if (bytes >= 1e12)
    std::snprintf(buf, sizeof buf, "%.3g TB", bytes / 1e12);
  else if (bytes >= 1e9)
    std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  else
    std::snprintf(buf, sizeof buf, "%.0f MB", std::max(1.0, bytes / 1e6));
  return buf;
}

std::string count(double n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, n < 1e7 ? "%.0f" : "%.3g", n);
  return buf;
}

}  // namespace

MemoryCase lattice_memory_case(const QrlParameters& lattice, const std::string& method,
                               const StaticOptions& solver, int realizations, int threads) {
  MemoryCase c;
  const double n = lattice.cells;
  c.particles = 4 * n * n * n;
  c.bonds = c.particles * bonds_per_particle(lattice.a_cut);
  c.angles = has_angle_springs(lattice) ? c.particles * angles_per_particle(lattice.a_cut, lattice.L_min) : 0;
  c.method = method;
  c.solver = solver;
  c.negative_stiffness = has_angle_springs(lattice) && lattice.c_phi0 < 0;
  c.threads = threads > 0 ? threads : hardware_threads();
  c.concurrent = method == "static" ? std::max(1, std::min(realizations, c.threads)) : 1;
  if (method == "static" && solver.solver == LinearSolver::petsc) {
    c.concurrent = 1;  // one realization at a time, across all ranks
    c.ranks = rank_count();
    c.ranks_here = std::max(1, std::min(c.ranks, ranks_on_this_machine()));
    c.side_over_cutoff = lattice_box(lattice)[0] / lattice.a_cut;
  }
  return c;
}

MemoryCase network_memory_case(const Network& network, const std::string& method,
                               const StaticOptions& solver, int threads) {
  MemoryCase c;
  c.particles = network.particle_count();
  c.bonds = static_cast<double>(network.bonds().size());
  c.angles = static_cast<double>(network.angles().size());
  c.method = method;
  c.solver = solver;
  for (const auto& b : network.bonds()) c.negative_stiffness = c.negative_stiffness || b.stiffness < 0;
  for (const auto& a : network.angles()) c.negative_stiffness = c.negative_stiffness || a.stiffness < 0;
  c.threads = threads > 0 ? threads : hardware_threads();
  return c;
}

MemoryEstimate estimate_memory(const MemoryCase& c) {
  MemoryEstimate e;
  double one = 0;        // one realization
  double processes = 1;  // the processes it spans on this machine (--solver petsc: the ranks here)
  const bool petsc = c.method == "static" && c.solver.solver == LinearSolver::petsc;
  if (c.method == "dynamic") {
    one = kDynamicPerParticle * c.particles + kDynamicPerBond * c.bonds + kDynamicPerAngle * c.angles;
    e.route = "dynamic relaxation";
  } else if (petsc) {
    const double serial = kPetscOverCg * (kStaticPerParticle * c.particles + kStaticPerBond * c.bonds +
                                          kStaticPerAngle * c.angles);
    const double P = c.ranks;
    const double halo = c.side_over_cutoff > 0 ? 1 + 2 * P / c.side_over_cutoff : 1;
    const double per_rank =
        kPetscFixed + (P == 1 ? serial : serial / P * halo * kPetscShared + kPetscPerSite * c.particles);
    processes = c.ranks_here;
    one = per_rank * processes;
    e.route = "static, PETSc, " + std::to_string(c.ranks_here) + " of " + std::to_string(c.ranks) +
              " rank(s) on this machine";
  } else {
    one = kStaticPerParticle * c.particles + kStaticPerBond * c.bonds + kStaticPerAngle * c.angles;
    e.cholmod = factorises_fine_hessian(c);
    if (e.cholmod) {
      const double per_particle = c.particles > 0 ? c.bonds / c.particles : 0;
      const double entries = kFactorEntriesPerP15 * std::pow(c.particles, 1.5) *
                             std::pow(per_particle / kReferenceBondsPerParticle, 2.0 / 3.0);
      // AMD's ordering fills more than METIS's (the default): 1.44x at N = 10 (data/bench.csv).
      one += kBytesPerFactorEntry * entries * (c.solver.ordering == qrl::Ordering::amd ? 1.5 : 1.0) + kCholmodFixed;
    }
    e.route = c.method == "nonlinear" ? "nonlinear minimisation"
              : e.cholmod             ? "static, CHOLMOD"
                                      : "static, CG";
  }
  const int workers = std::max(1, c.concurrent);
  e.resident_bytes = kBaseResident + workers * one;
  // OpenBLAS's buffer where BLAS is called: CHOLMOD, the two-level CG's coarse factor, PETSc's
  // multigrid set-up, and the nonlinear minimisation (Ceres's CHOLMOD below 3000 unknowns).
  const bool blas = c.method == "nonlinear" ||
                    (c.method == "static" && (e.cholmod || petsc ||
                                              c.solver.cg_preconditioner == qrl::CgPreconditioner::two_level));
  // Ceres factorises with CHOLMOD, whose supernodal loops take 4 OpenMP threads whatever the caller
  // allows (qrl caps them for its own factorisations only, linalg/cholmod_factor.cpp).
  const int threads = c.method == "nonlinear" ? std::max(c.threads, 4) : c.threads;
  // The address-space limit holds for each process: one rank's share, with PETSc's libraries and
  // MPI's start, which are mapped after this estimate.
  e.address_space_bytes = mapped_now() + (petsc ? kPetscMapped : 0.0) +
                          (1 + kUntouchedShare) * workers * one / processes +
                          (workers - 1) * (thread_stack() + kMallocArena) +
                          std::max(0, threads - workers) * thread_stack() +
                          (blas ? workers * kBlasBuffer : 0.0);
  return e;
}

MemoryAvailable memory_available() {
  MemoryAvailable a;
  const double physical =
      static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  const double cgroup = cgroup_limit();
  a.resident_bytes = physical > 0 ? std::min(physical, cgroup) : cgroup;
  a.resident_source = cgroup < physical ? "cgroup memory limit" : "physical memory";
  rlimit limit{};
  a.address_space_bytes = ::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY
                              ? static_cast<double>(limit.rlim_cur)
                              : kInfinity;
  return a;
}

void require_memory(const MemoryCase& c, const std::string& what) {
  const std::string size = what + " (" + count(c.particles) + " particles, ~" + count(c.bonds) +
                           " bonds" + (c.angles > 0 ? ", ~" + count(c.angles) + " angle springs" : "") +
                           (c.concurrent > 1 ? ", " + std::to_string(c.concurrent) + " realizations at once" : "") +
                           ")";
  if (c.method == "static" && (c.particles > INT_MAX / 3 || c.particles + 2 * c.bonds > INT_MAX))
    throw InvalidInput(size + " has ~" + count(c.particles + 2 * c.bonds) +
                       " Hessian blocks: more than the 2^31 - 1 its int indices allow (lower "
                       "--cells or --acut)");
  const MemoryEstimate e = estimate_memory(c);
  const MemoryAvailable a = memory_available();
  if (e.resident_bytes > a.resident_bytes)
    throw InvalidInput(size + " needs ~" + amount(e.resident_bytes) + " of memory (" + e.route +
                       "), " + amount(a.resident_bytes) + " available (" + a.resident_source +
                       "): lower --cells" + (c.concurrent > 1 ? " or --threads" : ""));
  if (e.address_space_bytes > a.address_space_bytes)
    throw InvalidInput(size + " needs ~" + amount(e.address_space_bytes) + " of address space (" +
                       e.route + ", with thread stacks and BLAS buffers), " +
                       amount(a.address_space_bytes) +
                       " available (the address-space limit, ulimit -v): raise the limit or lower --cells" +
                       (c.threads > 1 ? " or --threads" : ""));
}

std::string out_of_memory_message(const std::exception& e) {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  const MemoryAvailable a = memory_available();
  std::string message = std::string("out of memory (") + e.what() + "; peak resident " +
                        amount(1024.0 * static_cast<double>(usage.ru_maxrss)) + ", " +
                        amount(a.resident_bytes) + " " + a.resident_source;
  if (a.address_space_bytes < kInfinity)
    message += ", address-space limit (ulimit -v) " + amount(a.address_space_bytes);
  return message + ")";
}

}  // namespace qrl::internal
