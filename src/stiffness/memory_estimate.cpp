#include "stiffness/memory_estimate.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <thread>

#include "common/enum_names.hpp"
#include "linalg/cholmod_factor.hpp"
#include "mechanics/linear_response.hpp"
#include "mechanics/spring_system.hpp"
#include "parallel/ranks.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "stiffness/solver_choice.hpp"

namespace qrl {

namespace {
constexpr std::pair<StiffnessMethod, const char*> kMethodNames[] = {
    {StiffnessMethod::static_response, "static"},
    {StiffnessMethod::dynamic, "dynamic"},
    {StiffnessMethod::nonlinear, "nonlinear"},
};
}  // namespace

const char* to_string(StiffnessMethod value) { return internal::name_of(kMethodNames, value); }
bool from_string(const std::string& text, StiffnessMethod* value) {
  return internal::value_of(kMethodNames, text, value);
}
template <>
std::vector<std::string> names_of<StiffnessMethod>() { return internal::names_in(kMethodNames); }

bool MemoryOptions::is_valid(std::string* why) const {
  std::string message;
  if (realizations < 1)
    message = "MemoryOptions::realizations = " + std::to_string(realizations) + " (allowed: 1 or more)";
  else if (threads < 0)
    message = "MemoryOptions::threads = " + std::to_string(threads) + " (allowed: 0, all cores, or more)";
  if (why != nullptr && !message.empty()) *why = message;
  return message.empty();
}

}  // namespace qrl

namespace qrl::internal {

namespace {

constexpr double kMiB = 1048576.0;

// Fitted to fresh peaks (data/memory_peaks.csv, tools/memory_peaks.py: qrl-stiffness --threads 1
// at N = 4 … 80, both solvers, angle springs, a_cut = 3, two realizations at once, the dynamic and
// nonlinear routes, and qrl-fracture at N = 4 … 14): every row within −16 % … +18 %, tested at
// ±25 % (tests/stiffness/memory_estimate_test.cpp).
// The process before any lattice: code, libraries, CLI and I/O (13–14 MiB measured at N = 4).
constexpr double kBaseResident = 13 * kMiB;
// Static solve by block CG (two-level), per particle, bond and angle spring: positions, the
// spring system, the Hessian's 3×3 blocks, Ξ and the CG vectors (6 columns, ~10 vectors), the
// coarse factor: 3.5–4.5 KB per particle at 19.9 bonds per particle (N = 8 … 60, no trend), 80 B
// per extra bond at a_cut = 3, 85 B per angle spring (L_min = 0, N = 20). The CHOLMOD route keeps
// the network, H and Ξ but no CG vectors; its share is counted the same (its factor dominates).
constexpr double kStaticPerParticle = 905, kStaticPerBond = 150, kStaticPerAngle = 85;
// CHOLMOD on the fine Hessian, on top: 1.3 times the supernodal factor's storage that the analysis
// announces (8·xsize + 4·ssize bytes: the numeric factor, the supernodal workspace, H's scalar
// copy and the refinement's columns; measured 1.27 at N = 14 … 1.44 at N = 8 after the CG-like
// share), plus what the BLAS buffer and CHOLMOD's common touch. Without an analysis (parameters
// only): ~70·P^1.5 entries at 20 bonds per particle (analysed 53–69 at P = 256 … 32 000; for a
// 3D graph the separators grow as a_cut², i.e. as (bonds per particle)^(2/3)) of 11.9 bytes of
// storage each (analysed, N = 10 … 14), i.e. 15.5 bytes with the factor 1.3.
constexpr double kFactorOverStorage = 1.3, kCholmodFixed = 4 * kMiB;
constexpr double kFactorEntriesPerP15 = 70, kStoragePerFactorEntry = 11.9;
constexpr double kReferenceBondsPerParticle = 20.3;
// quasi_static_fracture, on top of the static CHOLMOD route: each spring's gradients, response
// and bookkeeping (433 B per bond) and the simplicial copy that its first rank-one update converts
// the factor into (0.09 of the supernodal storage, fitted to qrl-fracture at N = 8 and 14).
constexpr double kFractureOverStorage = 0.09, kFracturePerBond = 433;
// The nonlinear check (Ceres), on top of the static CG route's share: Ceres's residual blocks
// (~440 B per spring, LBFGS at N = 8) and, with Levenberg–Marquardt's sparse Cholesky, its normal
// matrix and factor (1.5 times the static factor's storage, N = 3 … 6).
constexpr double kCeresPerSpring = 440, kCeresFactorOverStorage = 1.5;
// Dynamic relaxation: positions, velocities, forces and the springs (1.7 KB per particle, N = 4 … 12).
constexpr double kDynamicPerParticle = 890, kDynamicPerBond = 40, kDynamicPerAngle = 110;
// --solver petsc, per rank (issue 17): PETSc's AIJ matrix (9 entries and their column indices per
// block, against CG's 3 doubles per bond block), its multigrid hierarchy and the transient block
// copy of H make one rank 1.13 times the CG estimate of then (2150 B per particle, 230 per bond,
// 140 per angle spring: 6066 MiB at N = 60 against 5356); on P ≥ 2 ranks each holds 1/P of that,
// times the halo (1 + 2·a_cut·P/L), times 1.23 for the entries it sends to other ranks (fitted to P = 2 at N = 40 and 60 and P = 3 at N = 40: within 5 %), plus
// 32 bytes per site of the whole lattice (the replayed sites, their owner and block row), plus
// 40 MiB per rank for PETSc's ~100 shared libraries and its start (fitted to N = 20, where they
// are a seventh of the peak).
constexpr double kPetscPerParticle = 1.13 * 2150, kPetscPerBond = 1.13 * 230, kPetscPerAngle = 1.13 * 140;
constexpr double kPetscShared = 1.23, kPetscPerSite = 32, kPetscFixed = 40 * kMiB;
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

}  // namespace

bool factorises_fine_hessian(const MemoryCase& c) {
  if (c.fracture) return true;
  if (c.method != StiffnessMethod::static_response) return false;
  // static_stiffness's unknowns: 3 per particle, less particle 0's translations.
  const auto unknowns = static_cast<long>(3 * c.particles - 3);
  return chosen_solver(c.solver, unknowns, c.negative_stiffness) == LinearSolver::cholmod;
}

namespace {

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

}  // namespace

MemoryCase lattice_memory_case(const QrlParameters& lattice, StiffnessMethod method, const StaticOptions& solver,
                               int realizations, int threads) {
  MemoryCase c;
  const double n = lattice.cells;
  c.particles = 4 * n * n * n;
  c.bonds = c.particles * bonds_per_particle(lattice.a_cut);
  c.angles = has_angle_springs(lattice) ? c.particles * angles_per_particle(lattice.a_cut, lattice.L_min) : 0;
  c.method = method;
  c.solver = solver;
  c.negative_stiffness = has_angle_springs(lattice) && lattice.c_phi0 < 0;
  c.threads = threads > 0 ? threads : hardware_threads();
  c.concurrent = method == StiffnessMethod::static_response ? std::max(1, std::min(realizations, c.threads)) : 1;
  if (method == StiffnessMethod::static_response && solver.solver == LinearSolver::petsc) {
    c.concurrent = 1;  // one realization at a time, across all ranks
    c.ranks = rank_count();
    c.ranks_here = std::max(1, std::min(c.ranks, ranks_on_this_machine()));
    c.side_over_cutoff = lattice_box(lattice)[0] / lattice.a_cut;
  }
  return c;
}

MemoryCase fracture_memory_case(const QrlParameters& lattice, int runs, int threads) {
  StaticOptions cholmod;
  cholmod.solver = LinearSolver::cholmod;
  MemoryCase c = lattice_memory_case(lattice, StiffnessMethod::static_response, cholmod, runs, threads);
  c.fracture = true;
  return c;
}

MemoryCase network_memory_case(const Network& network, StiffnessMethod method, const StaticOptions& solver,
                               int threads, bool fracture) {
  MemoryCase c;
  c.fracture = fracture;
  c.particles = network.particle_count();
  c.bonds = static_cast<double>(network.bonds().size());
  c.angles = static_cast<double>(network.angles().size());
  c.method = method;
  c.solver = solver;
  for (const auto& b : network.bonds()) c.negative_stiffness = c.negative_stiffness || b.stiffness < 0;
  for (const auto& a : network.angles()) c.negative_stiffness = c.negative_stiffness || a.stiffness < 0;
  c.threads = threads > 0 ? threads : hardware_threads();
  if (factorises_fine_hessian(c)) {
    // The Hessian static_stiffness would factorise (translations removed at particle 0): its
    // pattern is all the analysis reads.
    const SpringSystem system = make_spring_system(network);
    c.analysed_factor_bytes = analyse_factor_size(assemble_hessian_blocks(system, 0).upper(), solver.ordering).bytes;
  }
  return c;
}

namespace {

// One realization's static solve by CG, or the part of a CHOLMOD solve besides the factor.
double static_bytes(const MemoryCase& c) {
  return kStaticPerParticle * c.particles + kStaticPerBond * c.bonds + kStaticPerAngle * c.angles;
}

// The storage of the fine Hessian's supernodal factor: the analysis's when there was one, else the
// fitted law's.
double factor_storage(const MemoryCase& c) {
  if (c.analysed_factor_bytes >= 0) return c.analysed_factor_bytes;
  const double per_particle = c.particles > 0 ? c.bonds / c.particles : 0;
  const double entries = kFactorEntriesPerP15 * std::pow(c.particles, 1.5) *
                         std::pow(per_particle / kReferenceBondsPerParticle, 2.0 / 3.0);
  // AMD's ordering fills more than METIS's (the default): 1.44x at N = 10 (data/bench.csv).
  return kStoragePerFactorEntry * entries * (c.solver.ordering == Ordering::amd ? 1.5 : 1.0);
}

// The factor with CHOLMOD's workspace, as the static route holds it.
double factor_bytes(const MemoryCase& c) { return kFactorOverStorage * factor_storage(c) + kCholmodFixed; }

// One realization besides the process, and the factor's part of it, for the static route, the
// nonlinear check and the fracture.
double static_route_bytes(const MemoryCase& c, MemoryEstimate& e) {
  double one = static_bytes(c);
  e.cholmod = factorises_fine_hessian(c);
  if (e.cholmod) {
    e.factor_bytes = factor_bytes(c);
    e.factor_analysed = c.analysed_factor_bytes >= 0;
    one += e.factor_bytes;
  }
  if (c.fracture) {
    one += kFractureOverStorage * factor_storage(c) + kFracturePerBond * c.bonds;
    e.route = "quasi-static fracture, CHOLMOD";
  } else if (c.method == StiffnessMethod::nonlinear) {
    one += kCeresPerSpring * (c.bonds + c.angles);
    // Levenberg–Marquardt's sparse Cholesky (all k >= 0; LBFGS otherwise) below its size limit.
    if (!c.negative_stiffness && !least_squares_uses_cgnr(static_cast<long>(c.particles)))
      one += kCeresFactorOverStorage * factor_storage(c) + kCholmodFixed;
    e.route = "nonlinear minimisation";
  } else {
    e.route = e.cholmod ? "static, CHOLMOD" : "static, CG";
  }
  return one;
}

}  // namespace

MemoryEstimate estimate_memory(const MemoryCase& c) {
  MemoryEstimate e;
  double one = 0;        // one realization
  double processes = 1;  // the processes it spans on this machine (--solver petsc: the ranks here)
  const bool petsc = c.method == StiffnessMethod::static_response && c.solver.solver == LinearSolver::petsc;
  if (c.method == StiffnessMethod::dynamic) {
    one = kDynamicPerParticle * c.particles + kDynamicPerBond * c.bonds + kDynamicPerAngle * c.angles;
    e.route = "dynamic relaxation";
  } else if (petsc) {
    const double serial = kPetscPerParticle * c.particles + kPetscPerBond * c.bonds + kPetscPerAngle * c.angles;
    const double P = c.ranks;
    const double halo = c.side_over_cutoff > 0 ? 1 + 2 * P / c.side_over_cutoff : 1;
    const double per_rank =
        kPetscFixed + (P == 1 ? serial : serial / P * halo * kPetscShared + kPetscPerSite * c.particles);
    processes = c.ranks_here;
    one = per_rank * processes;
    e.route = "static, PETSc, " + std::to_string(c.ranks_here) + " of " + std::to_string(c.ranks) +
              " rank(s) on this machine";
  } else {
    one = static_route_bytes(c, e);
  }
  const int workers = std::max(1, c.concurrent);
  e.resident_bytes = kBaseResident + workers * one;
  // OpenBLAS's buffer where BLAS is called: CHOLMOD, the two-level CG's coarse factor, PETSc's
  // multigrid set-up, and the nonlinear minimisation (Ceres's CHOLMOD below 3000 unknowns).
  const bool blas = c.method == StiffnessMethod::nonlinear ||
                    (c.method == StiffnessMethod::static_response && (e.cholmod || petsc ||
                                              c.solver.cg_preconditioner == qrl::CgPreconditioner::two_level));
  // Ceres factorises with CHOLMOD, whose supernodal loops take 4 OpenMP threads whatever the caller
  // allows (qrl caps them for its own factorisations only, linalg/cholmod_factor.cpp).
  const int threads = c.method == StiffnessMethod::nonlinear ? std::max(c.threads, 4) : c.threads;
  // The address-space limit holds for each process: one rank's share, with PETSc's libraries and
  // MPI's start, which are mapped after this estimate.
  e.address_space_bytes = mapped_now() + (petsc ? kPetscMapped : 0.0) +
                          (1 + kUntouchedShare) * workers * one / processes +
                          (workers - 1) * (thread_stack() + kMallocArena) +
                          std::max(0, threads - workers) * thread_stack() +
                          (blas ? workers * kBlasBuffer : 0.0);
  return e;
}

}  // namespace qrl::internal

namespace qrl {

namespace {
void require_valid(const MemoryOptions& options) {
  std::string why;
  if (!options.is_valid(&why) || !options.solver.is_valid(&why)) throw InvalidInput(why);
}
}  // namespace

MemoryEstimate estimate_memory(const QrlParameters& lattice, const MemoryOptions& options) {
  validate(lattice);
  require_valid(options);
  internal::MemoryCase c = internal::lattice_memory_case(lattice, options.method, options.solver,
                                                         options.realizations, options.threads);
  c.fracture = options.fracture;
  return internal::estimate_memory(c);
}

MemoryEstimate estimate_memory(const Network& network, const MemoryOptions& options) {
  require_valid(options);
  internal::MemoryCase c = internal::network_memory_case(network, options.method, options.solver, options.threads,
                                                         options.fracture);
  return internal::estimate_memory(c);
}

}  // namespace qrl
