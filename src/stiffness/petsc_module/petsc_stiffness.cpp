// The PETSc side of the distributed static solver (issue 17), built as a module of its own
// (qrl_petsc.so) that stiffness/distributed_stiffness.cpp loads on the first --solver petsc: PETSc
// and its libraries (~100 shared objects, ~80 ms and 25 MB at every start) are thus loaded only by
// the runs that use them. H and Ξ assembled by the ranks from the springs they own, CG with
// algebraic multigrid in PETSc, C in the energy form summed over the ranks.
#include <mpi.h>
#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "common/text.hpp"
#include "linalg/cholmod_factor.hpp"
#include "parallel/ranks.hpp"
#include "mechanics/linear_response.hpp"
#include "mechanics/spring_system.hpp"
#include "qrl/error.hpp"
#include "stiffness/distributed_stiffness.hpp"
#include "stiffness/lattice_partition.hpp"
#include "stiffness/static_evidence.hpp"
#include "stiffness/stiffness_bytes.hpp"

namespace qrl::internal {

namespace {

// PETSc reports errors by code; each call's code becomes an exception naming the call. (Not marked
// Shared: a call may fail on one rank only. Every refusal below that rests on values reduced over
// the ranks is raised by all of them together and is thrown as Shared<E>, parallel/ranks.hpp.)
void check(PetscErrorCode code, const char* call) {
  if (code == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(code, &text, nullptr);
  const std::string what = std::string("PETSc: ") + call + " failed: " + (text ? text : "unknown error");
  if (code == PETSC_ERR_MEM) throw OutOfMemory(what);  // exit 1, as every failed allocation
  throw SolverFailure(what);
}
#define QRL_PETSC(call) check((call), #call)

// Runs f, whose refusals every rank reaches together (they rest on the same input or on values
// reduced over the ranks; no PETSc call inside), and throws them marked Shared.
template <class F>
void on_every_rank(F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    throw Shared<InvalidInput>(e.what());
  } catch (const UnstableLattice& e) {
    throw Shared<UnstableLattice>(e.what());
  } catch (const SolverFailure& e) {
    throw Shared<SolverFailure>(e.what());
  }
}

// A PETSc object destroyed with its owner.
template <class T, PetscErrorCode (*destroy)(T*)>
class Owned {
 public:
  Owned() = default;
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  ~Owned() {
    if (object_) destroy(&object_);
  }
  T* out() { return &object_; }
  operator T() const { return object_; }

 private:
  T object_ = nullptr;
};
using OwnedMat = Owned<Mat, MatDestroy>;
using OwnedVec = Owned<Vec, VecDestroy>;
using OwnedKsp = Owned<KSP, KSPDestroy>;
using OwnedIs = Owned<IS, ISDestroy>;
using OwnedScatter = Owned<VecScatter, VecScatterDestroy>;

// PETSc started on first use: with MPI_COMM_WORLD (starting MPI too where no launcher did), without
// its signal handlers (the tools' own handle SIGINT and SIGTERM), its errors returned, not printed.
void start_petsc() {
  PetscBool started = PETSC_FALSE, finished = PETSC_FALSE;
  QRL_PETSC(PetscInitialized(&started));
  QRL_PETSC(PetscFinalized(&finished));
  if (finished)
    throw Shared<SolverFailure>(
        "--solver petsc: PETSc was already finalised in this process and cannot be restarted");
  if (started) return;
  QRL_PETSC(PetscOptionsSetValue(nullptr, "-no_signal_handler", nullptr));
  QRL_PETSC(PetscInitializeNoArguments());
  QRL_PETSC(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr));
}

// KSPSetFromOptions with the user's PETSC_OPTIONS (the same on every rank: the tools compare them
// at start, app/tool_main.cpp): PETSc's refusal of an option, or a Krylov method other than
// CG, whose Lanczos values give the bound of the error of C (solve_by_petsc), is invalid input.
// (PETSc 3.18's FCG computes them with CG's routine on its own, differently laid out, data: a crash.)
void apply_petsc_options(KSP ksp) {
  const PetscErrorCode code = KSPSetFromOptions(ksp);
  if (code != 0) {
    const char* text = nullptr;
    PetscErrorMessage(code, &text, nullptr);
    throw Shared<InvalidInput>(std::string("PETSC_OPTIONS: PETSc refused an option (") +
                               (text ? text : "unknown error") + "): see PETSc's manual for -ksp_* and -pc_*");
  }
  KSPType type = nullptr;
  QRL_PETSC(KSPGetType(ksp, &type));
  if (std::string(type) != KSPCG)
    throw Shared<InvalidInput>(std::string("PETSC_OPTIONS: -ksp_type ") + type +
                               " is not supported with --solver petsc (the error bound of C needs the "
                               "Lanczos values of conjugate gradients): allowed is -ksp_type cg");
  // Without a norm CG cannot tell that it converged: it goes on to a zero residual, where p·Hp = 0
  // reads as non-positive curvature, and a stable lattice would be called unstable.
  KSPNormType norm = KSP_NORM_DEFAULT;
  QRL_PETSC(KSPGetNormType(ksp, &norm));
  if (norm == KSP_NORM_NONE)
    throw Shared<InvalidInput>(
        "PETSC_OPTIONS: -ksp_norm_type none is not supported with --solver petsc (conjugate gradients "
        "could not tell when they converged): allowed are unpreconditioned (qrl's), preconditioned, natural");
}

// KSPSetUp: a preconditioner that PETSc lacks for this matrix or rank count (-pc_type ilu on several
// ranks, a factorisation package not installed) is a refused option. Raised by each rank (a set-up
// may fail on some only), so not marked Shared.
void set_up(KSP ksp) {
  const PetscErrorCode code = KSPSetUp(ksp);
  if (code != PETSC_ERR_SUP && code != PETSC_ERR_MISSING_FACTOR) return check(code, "KSPSetUp(ksp)");
  const char* text = nullptr;
  PetscErrorMessage(code, &text, nullptr);
  throw InvalidInput(std::string("PETSC_OPTIONS: PETSc cannot set up the solver they ask for (") +
                     (text ? text : "unknown error") + "): see PETSc's manual for -pc_type");
}

double max_over_ranks(double value) {
  double out = value;
  MPI_Allreduce(&value, &out, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  return out;
}
double min_over_ranks(double value) { return -max_over_ranks(-value); }

// natural_units of the whole network from the ranks' owned springs: the mean bond length and the
// largest stiffness, as powers of two (so that C is the serial one scaled exactly).
UnitScale global_natural_units(const SpringSystem& owned) {
  double sums[2] = {0.0, static_cast<double>(owned.bonds.size())};
  for (const PeriodicBond& b : owned.bonds) sums[0] += b.rest_length;
  sum_over_ranks(sums, 2);
  UnitScale unit;
  unit.length = power_of_two(sums[0] / sums[1]);
  double largest = 0.0;
  for (const PeriodicBond& b : owned.bonds) largest = std::max(largest, std::abs(b.stiffness));
  for (const PeriodicAngle& a : owned.angles)
    largest = std::max(largest, std::abs(a.stiffness) / (unit.length * unit.length));
  unit.stiffness = power_of_two(max_over_ranks(largest));
  return unit;
}

// An upper bound of stiffness_contrast of the whole network: the largest |k| over the smallest of
// the ranks' median |k| (at least half of every rank's springs, so of all, are ≥ that median).
double global_contrast_bound(const SpringSystem& owned) {
  double largest = 0.0;
  for (const PeriodicBond& b : owned.bonds) largest = std::max(largest, std::abs(b.stiffness));
  for (const PeriodicAngle& a : owned.angles) largest = std::max(largest, std::abs(a.stiffness));
  const double local_contrast = stiffness_contrast(owned);
  const bool any = !owned.bonds.empty() || !owned.angles.empty();
  const double median = any ? largest / local_contrast : std::numeric_limits<double>::infinity();
  const double smallest_median = min_over_ranks(median);
  const double global_largest = max_over_ranks(largest);
  return smallest_median > 0 ? global_largest / smallest_median : std::numeric_limits<double>::infinity();
}

// The rows of H, Ξ and U: particle 0 fixed (its rows removed, as the serial path: the three
// translations go with it, and H is positive definite on the rest), the other particles numbered
// by owning rank, ascending within each, so that each rank's rows are one contiguous range.
struct Numbering {
  std::vector<int> block_of;  // site → block row, −1 for the fixed particle 0
  int first = 0, owned = 0;   // this rank's block rows [first, first + owned)
};

Numbering numbering(const RankRegion& region) {
  std::vector<int> per_rank(size_t(region.ranks), 0);
  for (long s = 1; s < region.sites; ++s) ++per_rank[size_t(region.owner[size_t(s)])];
  std::vector<int> next(size_t(region.ranks), 0);
  for (int r = 1; r < region.ranks; ++r) next[size_t(r)] = next[size_t(r) - 1] + per_rank[size_t(r) - 1];
  Numbering out;
  out.first = next[size_t(region.rank)];
  out.owned = per_rank[size_t(region.rank)];
  out.block_of.assign(size_t(region.sites), -1);
  for (long s = 1; s < region.sites; ++s) out.block_of[size_t(s)] = next[size_t(region.owner[size_t(s)])]++;
  return out;
}

// H from the owned springs (their k·g⊗g, mechanics' assembly on the region), added into a
// preallocated parallel AIJ matrix of block size 3; blocks of other ranks' rows travel in the
// assembly.
void assemble_hessian(const RankRegion& region, const SpringSystem& owned, const Numbering& rows, Mat H) {
  std::vector<PetscInt> here, elsewhere;
  for (std::size_t p = 0, o = 0; p < region.global_of.size(); ++p) {
    const int site = region.global_of[p];
    if (region.owner[size_t(site)] != region.rank) continue;
    if (site != 0) {
      // Particle 0's column is not in the matrix; 1 slot too many is harmless.
      here.push_back(region.coupled_here[o]);
      elsewhere.push_back(region.coupled_elsewhere[o]);
    }
    ++o;
  }
  QRL_PETSC(MatSetSizes(H, 3 * rows.owned, 3 * rows.owned, PETSC_DETERMINE, PETSC_DETERMINE));
  QRL_PETSC(MatSetType(H, MATAIJ));
  QRL_PETSC(MatSetBlockSize(H, 3));
  QRL_PETSC(MatXAIJSetPreallocation(H, 3, here.data(), elsewhere.data(), nullptr, nullptr));
  {
    const BlockSparse3 blocks = assemble_hessian_blocks(owned, -1);
    std::vector<PetscInt> columns;
    std::vector<Eigen::Matrix3d> row_blocks;
    // One block row at a time, as PETSc takes it: the 3 × 3·columns values row by row.
    Eigen::Matrix<PetscScalar, 3, Eigen::Dynamic, Eigen::RowMajor> values;
    for (int b = 0; b < owned.particles; ++b) {
      const PetscInt row = rows.block_of[size_t(region.global_of[size_t(b)])];
      if (row < 0) continue;
      columns.clear();
      row_blocks.clear();
      blocks.for_each_block(b, [&](int column, const Eigen::Matrix3d& block) {
        const int global_column = rows.block_of[size_t(region.global_of[size_t(column)])];
        if (global_column < 0) return;
        columns.push_back(global_column);
        row_blocks.push_back(block);
      });
      values.resize(3, 3 * static_cast<Eigen::Index>(row_blocks.size()));
      for (std::size_t k = 0; k < row_blocks.size(); ++k)
        values.middleCols<3>(3 * Eigen::Index(k)) = row_blocks[k];
      QRL_PETSC(MatSetValuesBlocked(H, 1, &row, static_cast<PetscInt>(columns.size()), columns.data(),
                                    values.data(), ADD_VALUES));
    }
  }
  QRL_PETSC(MatAssemblyBegin(H, MAT_FINAL_ASSEMBLY));
  QRL_PETSC(MatAssemblyEnd(H, MAT_FINAL_ASSEMBLY));
}

// A fixed pseudo-random vector over the rows in site order (the serial path's probe, the same for
// any rank count), entries in [−½, ½), scaled by `scale`.
void fill_probe(const RankRegion& region, const Numbering& rows, double scale, Vec probe) {
  PetscScalar* v = nullptr;
  QRL_PETSC(VecGetArray(probe, &v));
  ProbeSequence sequence;
  for (long s = 1; s < region.sites; ++s)
    for (int c = 0; c < 3; ++c) {
      const double value = sequence.next();
      if (region.owner[size_t(s)] == region.rank) v[3 * (rows.block_of[size_t(s)] - rows.first) + c] = value * scale;
    }
  QRL_PETSC(VecRestoreArray(probe, &v));
}

// U at every particle of the region (halo included) as mechanics' relaxed_stiffness takes it: rows
// in local order, without the fixed particle's.
class HaloGather {
 public:
  HaloGather(const RankRegion& region, const Numbering& rows, Vec global) {
    std::vector<PetscInt> from;
    fixed_ = -1;
    for (std::size_t p = 0; p < region.global_of.size(); ++p) {
      const int row = rows.block_of[size_t(region.global_of[p])];
      if (row < 0) {
        fixed_ = static_cast<int>(p);
        continue;
      }
      for (int c = 0; c < 3; ++c) from.push_back(3 * row + c);
    }
    const PetscInt n = static_cast<PetscInt>(from.size());
    OwnedIs source;
    QRL_PETSC(ISCreateGeneral(PETSC_COMM_SELF, n, from.data(), PETSC_COPY_VALUES, source.out()));
    QRL_PETSC(VecCreateSeq(PETSC_COMM_SELF, n, local_.out()));
    QRL_PETSC(VecScatterCreate(global, source, local_, nullptr, scatter_.out()));
  }
  int fixed() const { return fixed_; }
  // Column c of U gathered into the region's rows.
  void gather(Vec global, MultiVector& U, int c) {
    QRL_PETSC(VecScatterBegin(scatter_, global, local_, INSERT_VALUES, SCATTER_FORWARD));
    QRL_PETSC(VecScatterEnd(scatter_, global, local_, INSERT_VALUES, SCATTER_FORWARD));
    const PetscScalar* v = nullptr;
    PetscInt n = 0;
    QRL_PETSC(VecGetLocalSize(local_, &n));
    QRL_PETSC(VecGetArrayRead(local_, &v));
    if (U.rows() != n) U.setZero(n, 6);
    for (PetscInt i = 0; i < n; ++i) U(i, c) = v[i];
    QRL_PETSC(VecRestoreArrayRead(local_, &v));
  }

 private:
  int fixed_ = -1;
  OwnedVec local_;
  OwnedScatter scatter_;
};

// The energy form of V·C, summed over the ranks' owned springs in rank order.
RelaxedStiffness distributed_relaxed_stiffness(const SpringSystem& owned, HaloGather& halo, Vec* U_columns) {
  MultiVector U;
  for (int c = 0; c < 6; ++c) halo.gather(U_columns[c], U, c);
  RelaxedStiffness r = relaxed_stiffness(owned, Matrix6d::Identity(), U, halo.fixed());
  // The serial round-off model takes ε·√M·Σ|k|δ² for a sum of M springs; a rank's estimate has √M_r
  // of its own M_r. Scaled by √(M/M_r) its energy part is the serial one's share (and the rest,
  // 4ε·Σ|k|·|δ|·size, only larger): the estimate is never below the serial path's.
  const double mine = static_cast<double>(owned.bonds.size() + owned.angles.size());
  double all = mine;
  sum_over_ranks(&all, 1);
  if (mine > 0) r.rounding *= std::sqrt(all / mine);
  // solved, mixed and rounding, one reduction.
  std::vector<double> sums(36 + 36 + 6);
  Eigen::Map<Matrix6d>(sums.data()) = r.solved;
  Eigen::Map<Matrix6d>(sums.data() + 36) = r.mixed;
  Eigen::Map<Eigen::Matrix<double, 6, 1>>(sums.data() + 72) = r.rounding;
  sum_over_ranks(sums.data(), static_cast<int>(sums.size()));
  r.solved = Eigen::Map<Matrix6d>(sums.data());
  r.mixed = Eigen::Map<Matrix6d>(sums.data() + 36);
  r.rounding = Eigen::Map<Eigen::Matrix<double, 6, 1>>(sums.data() + 72);
  return r;
}

// CG with GAMG on H, the first tolerances (`floor` the absolute one) and PETSC_OPTIONS, set up.
void set_up_solver(Mat H, double floor, const StaticOptions& options, KSP* ksp) {
  QRL_PETSC(KSPCreate(PETSC_COMM_WORLD, ksp));
  QRL_PETSC(KSPSetOperators(*ksp, H, H));
  QRL_PETSC(KSPSetType(*ksp, KSPCG));
  PC pc = nullptr;
  QRL_PETSC(KSPGetPC(*ksp, &pc));
  // Smoothed aggregation with its default near-null space for block size 3: the three translations.
  // Measured on QRLs (k_dev 0.67, bonds, one rank): the six rigid-body modes of the coordinates
  // (MatNullSpaceCreateRigidBody) save iterations (N = 20: 60 against 69 over the six columns; N = 40:
  // 60 against 71) but double the setup (N = 20: 1.9 s against 0.8 s; N = 40: 18.6 s against 8.6 s)
  // and cost more per cycle, 5.4 s against 4.2 s and 55 s against 46 s in all; in a periodic box
  // the rotations are not even modes of the lattice. Point-block Jacobi alone takes 1192
  // iterations (N = 20, 7.7 s), block Jacobi with incomplete Cholesky per rank 459 (8.9 s).
  QRL_PETSC(PCSetType(pc, PCGAMG));
  // ‖HU − Ξ‖ itself, as the serial CG measures it, not the preconditioned residual.
  QRL_PETSC(KSPSetNormType(*ksp, KSP_NORM_UNPRECONDITIONED));
  // Lanczos's extreme Ritz values of M⁻¹H, for the bound of the error below.
  QRL_PETSC(KSPSetComputeSingularValues(*ksp, PETSC_TRUE));
  // The iteration limit before KSPSetFromOptions and KSPSetUp: CG sizes its Lanczos arrays (for the
  // extreme singular values) by the limit at set-up, and a limit raised afterwards overruns them.
  // A -ksp_max_it in PETSC_OPTIONS overrides it; the solves below change only the tolerances.
  QRL_PETSC(KSPSetTolerances(*ksp, options.cg_tolerance, floor, PETSC_DEFAULT, options.cg_max_iterations));
  // PETSC_OPTIONS may tune the solver (-pc_gamg_*, -mg_levels_*); the error evidence checks whatever runs.
  apply_petsc_options(*ksp);
  // The multigrid set-up makes the first BLAS calls (LAPACK's QR of the aggregates' near-null space).
  require_blas_memory(0, "--solver petsc's multigrid set-up");
  set_up(*ksp);
}

// The runs of one KSP: each to a tolerance (from zero or from the solution's current value),
// refused with the reason when CG fails; and the smallest eigenvalue of M⁻¹H from every run's
// Lanczos (an upper estimate of it, which a pseudo-random right-hand side makes reliable: the
// strain columns' Krylov spaces can miss an isolated small eigenvalue, as in the serial path).
class KspRuns {
 public:
  KspRuns(KSP ksp, double floor) : ksp_(ksp), floor_(floor) {
    // --cg-max-iterations, or PETSC_OPTIONS' -ksp_max_it
    QRL_PETSC(KSPGetTolerances(ksp_, nullptr, nullptr, &divergence_, &max_iterations_));
  }

  int operator()(Vec rhs, Vec solution, double tolerance, bool from_guess) {
    QRL_PETSC(KSPSetTolerances(ksp_, tolerance, floor_, divergence_, max_iterations_));
    QRL_PETSC(KSPSetInitialGuessNonzero(ksp_, from_guess ? PETSC_TRUE : PETSC_FALSE));
    QRL_PETSC(KSPSolve(ksp_, rhs, solution));
    KSPConvergedReason reason;
    QRL_PETSC(KSPGetConvergedReason(ksp_, &reason));
    PetscInt iterations = 0;
    QRL_PETSC(KSPGetIterationNumber(ksp_, &iterations));
    if (reason == KSP_DIVERGED_INDEFINITE_MAT || reason == KSP_DIVERGED_INDEFINITE_PC)
      throw Shared<UnstableLattice>(
          std::string("conjugate gradients met a direction of non-positive curvature of H (") +
          KSPConvergedReasons[reason] + "): the lattice is mechanically unstable");
    if (reason < 0)
      throw Shared<SolverFailure>("--solver petsc: conjugate gradients did not reach the tolerance " +
                                  significant(tolerance) + " (" + KSPConvergedReasons[reason] + " after " +
                                  std::to_string(iterations) + " iterations; the limit is " +
                                  std::to_string(max_iterations_) +
                                  " (--cg-max-iterations, or -ksp_max_it in PETSC_OPTIONS), allowed is >= 1)");
    if (iterations > 0) {
      PetscReal largest = 0, smallest = 0;
      QRL_PETSC(KSPComputeExtremeSingularValues(ksp_, &largest, &smallest));
      if (smallest > 0) lambda_min = std::min(lambda_min, static_cast<double>(smallest));
    }
    return static_cast<int>(iterations);
  }

  double lambda_min = std::numeric_limits<double>::infinity();

 private:
  KSP ksp_;
  double floor_;
  PetscReal divergence_ = 0;
  PetscInt max_iterations_ = 0;
};

// The solve of H U = Ξ (six columns) by CG with GAMG, in up to three rounds of tolerances ten times
// tighter while the estimated error of C exceeds the promise, as the serial CG; sets s.relaxed, the
// per-column ‖e_c‖²_H estimates and the promise met, and the diagnostics.
void solve_by_petsc(const RankRegion& region, const SpringSystem& owned, const Numbering& rows, Mat H, Vec* xi,
                    double scale, bool negative, const StaticOptions& options, StiffnessDiagnostics& diag,
                    StiffnessTimings& time, RelaxationEvidence& s) {
  auto t = Clock::now();
  OwnedKsp ksp;
  const double floor = std::numeric_limits<double>::epsilon() * scale;
  set_up_solver(H, floor, options, ksp.out());
  PC pc = nullptr;
  QRL_PETSC(KSPGetPC(ksp, &pc));
  time.analyse = seconds_since(t);

  t = Clock::now();
  OwnedVec columns[6], residual, z, probe, probe_solution;
  Vec U[6];
  for (int c = 0; c < 6; ++c) {
    QRL_PETSC(VecDuplicate(xi[c], columns[c].out()));
    QRL_PETSC(VecSet(columns[c], 0.0));
    U[c] = columns[c];
  }
  QRL_PETSC(VecDuplicate(xi[0], residual.out()));
  QRL_PETSC(VecDuplicate(xi[0], z.out()));
  HaloGather halo(region, rows, U[0]);

  KspRuns run(ksp, floor);
  const double xi_squared = diag.xi_norm * diag.xi_norm;
  QRL_PETSC(VecDuplicate(xi[0], probe.out()));
  QRL_PETSC(VecDuplicate(xi[0], probe_solution.out()));
  fill_probe(region, rows, std::sqrt(xi_squared / 6.0), probe);
  // Solved to kProbeTolerance at least, as serially, so that its Ritz value is near λ_min.
  run(probe, probe_solution, std::min(options.cg_tolerance, kProbeTolerance), false);

  double tolerance = options.cg_tolerance;
  constexpr int kRounds = 3;
  for (int round = 0; round < kRounds; ++round) {
    double residual_squared = 0;
    for (int c = 0; c < 6; ++c) {
      diag.iterations += run(xi[c], U[c], tolerance, round > 0);
      // ‖e‖²_H = rᵀH⁻¹r ≤ rᵀM⁻¹r / λ_min(M⁻¹H) for the true residual r = Ξ − HU (M the GAMG cycle,
      // symmetric positive definite), the serial CG's residual bound.
      QRL_PETSC(MatMult(H, U[c], residual));
      QRL_PETSC(VecAYPX(residual, -1.0, xi[c]));
      QRL_PETSC(PCApply(pc, residual, z));
      PetscScalar rz = 0;
      PetscReal norm = 0;
      QRL_PETSC(VecDot(residual, z, &rz));
      QRL_PETSC(VecNorm(residual, NORM_2, &norm));
      residual_squared += norm * norm;
      // rᵀM⁻¹r < 0 shows a preconditioner (of PETSC_OPTIONS) that is not positive definite: no bound.
      s.solver_error(c) = std::isfinite(run.lambda_min) && rz >= 0 ? rz / run.lambda_min
                                                                   : std::numeric_limits<double>::infinity();
    }
    diag.residual = std::sqrt(residual_squared / xi_squared);
    s.relaxed = distributed_relaxed_stiffness(owned, halo, U);
    const double estimate = s.relative_error();
    s.promise_met = s.achievable();
    if (estimate <= s.promise_met) break;
    if (round + 1 == kRounds)
      throw Shared<SolverFailure>(
          "--solver petsc: the estimated relative error of C from conjugate gradients, " + significant(estimate) +
          ", is above the promised " + significant(s.promise_met) + " (--cg-tol " + significant(options.cg_tolerance) +
          ", allowed is 0 < cg-tol < 1)");
    tolerance *= 0.1;
  }
  diag.rcond = std::numeric_limits<double>::quiet_NaN();
  diag.stability = negative ? Stability::cg_curvature : Stability::construction;
  time.solve = seconds_since(t);
}

// Ξ of the rank's springs into six parallel vectors (rows of other ranks travel in the assembly);
// returns the rank's part of the Born term B.
Matrix6d assemble_xi(const RankRegion& region, const SpringSystem& owned, const Numbering& rows, Mat H,
                     OwnedVec (&xi_columns)[6], Vec (&xi)[6]) {
  StrainResponse strain = assemble_strain_response(owned);
  for (int c = 0; c < 6; ++c) {
    QRL_PETSC(MatCreateVecs(H, nullptr, xi_columns[c].out()));
    xi[c] = xi_columns[c];
    QRL_PETSC(VecSet(xi[c], 0.0));
    for (int p = 0; p < owned.particles; ++p) {
      const int row = rows.block_of[size_t(region.global_of[size_t(p)])];
      if (row < 0) continue;
      const PetscInt index[3] = {3 * row, 3 * row + 1, 3 * row + 2};
      const PetscScalar value[3] = {strain.xi(3 * p, c), strain.xi(3 * p + 1, c), strain.xi(3 * p + 2, c)};
      QRL_PETSC(VecSetValues(xi[c], 3, index, value, ADD_VALUES));
    }
    QRL_PETSC(VecAssemblyBegin(xi[c]));
    QRL_PETSC(VecAssemblyEnd(xi[c]));
  }
  return strain.born;
}

// The rank's region of the lattice, refused when a particle is held by fewer than 3 springs;
// the spring counts over all ranks into *springs (when given).
RankRegion checked_region(const QrlParameters& lattice, int realization, SpringCounts* springs) {
  RankRegion region = rank_region(lattice, realization);
  if (min_over_ranks(region.fewest_springs) < 3)
    throw Shared<UnstableLattice>(
        "some particles are held by fewer than 3 springs, so the lattice is floppy: each can move "
        "normal to its springs at no energy cost. Raise the cutoff a_cut or lower k_dev.");
  if (springs != nullptr) {
    double counts[2] = {double(region.network.bonds().size()), double(region.network.angles().size())};
    sum_over_ranks(counts, 2);  // exact: counts far below 2^53
    springs->bonds = static_cast<long>(counts[0]), springs->angles = static_cast<long>(counts[1]);
  }
  return region;
}

// ‖Ξ‖_F of the six parallel columns.
double frobenius_norm(Vec (&xi)[6]) {
  double squared = 0;
  for (int c = 0; c < 6; ++c) {
    PetscReal norm = 0;
    QRL_PETSC(VecNorm(xi[c], NORM_2, &norm));
    squared += norm * norm;
  }
  return std::sqrt(squared);
}

// Rank 0's result on every rank (the reductions already agree; the timings differ).
void share_root_result(StiffnessResult& result) {
  ByteWriter out;
  put(out, result);
  const std::string shared = broadcast_from_root(out.bytes());
  ByteReader in(shared);
  get(in, result);
}

StiffnessResult solve_across_ranks(const QrlParameters& lattice, int realization,
                                   const StaticOptions& options, SpringCounts* springs) {
  const auto start = Clock::now();
  std::string invalid;
  if (!options.is_valid(&invalid)) throw Shared<InvalidInput>("static_stiffness: " + invalid);
  if (options.components != Components::all)
    throw Shared<InvalidInput>(std::string("--components ") + to_string(options.components) +
                               " is not supported with --solver petsc: allowed is --components all");
  on_every_rank([&] { validate(lattice); });
  start_petsc();
  StiffnessResult result;
  StiffnessDiagnostics& diag = result.diagnostics;
  StiffnessTimings& time = result.timings;

  // The region's springs; their connection counts as assembly here (the serial path has the whole
  // network before it starts).
  auto t = Clock::now();
  RankRegion region = checked_region(lattice, realization, springs);
  // A generated lattice is at rest and connected by construction (its sites lie within the cutoff
  // of many others), which the serial path checks for networks of any origin.
  SpringSystem owned = make_spring_system(region.network);
  region.network = Network();  // the springs live on in `owned` (N = 60, one rank: 450 MB less)
  const UnitScale unit = global_natural_units(owned);
  rescale(owned, unit);
  const Numbering rows = numbering(region);
  OwnedMat H;
  QRL_PETSC(MatCreate(PETSC_COMM_WORLD, H.out()));
  assemble_hessian(region, owned, rows, H);
  MatInfo info;
  QRL_PETSC(MatGetInfo(H, MAT_GLOBAL_SUM, &info));
  diag.hessian_nonzeros = static_cast<long>(info.nz_used);
  time.assemble = seconds_since(t);

  // Ξ into six parallel vectors (rows of other ranks travel in the assembly), B summed over ranks.
  t = Clock::now();
  OwnedVec xi_columns[6];
  Vec xi[6];
  Matrix6d born = assemble_xi(region, owned, rows, H, xi_columns, xi);
  sum_over_ranks(born.data(), 36);
  diag.xi_norm = frobenius_norm(xi);
  double trace = hessian_trace(owned);
  sum_over_ranks(&trace, 1);
  const double scale = std::sqrt(trace) * std::sqrt(std::max(born.trace(), 0.0));
  const bool negative = max_over_ranks(has_negative_stiffness(owned) ? 1.0 : 0.0) > 0;
  time.born = seconds_since(t);

  RelaxationEvidence s(6, promised_relative_error(options));
  if (scale > 0 && diag.xi_norm > kNoRelaxation * scale) {
    diag.solver = "petsc";
    solve_by_petsc(region, owned, rows, H, xi, scale, negative, options, diag, time, s);
  } else {
    if (negative)
      throw Shared<InvalidInput>(
          "--solver petsc cannot prove a lattice with negative stiffnesses stable without a "
          "relaxation to solve: use --solver cholmod");
    diag.relaxed = false;
    diag.solver = "none";
    diag.stability = Stability::construction;
    s.relaxed.solved = born;
    s.relaxed.mixed = born;
    s.relaxed.rounding = 4.0 * std::numeric_limits<double>::epsilon() * born.diagonal().cwiseAbs();
  }
  // The error estimate, C in the network's units and its refusals, as the serial path's, with an
  // upper bound of the contrast (no rank has every spring's stiffness).
  const StiffnessContrast contrast{diag.relaxed ? global_contrast_bound(owned) : 0.0, true};
  on_every_rank([&] {
    stiffness_with_diagnostics(contrast, unit, owned.box.prod(), Components::all, s, result);
  });
  time.total = seconds_since(start);

  share_root_result(result);
  return result;
}

}  // namespace

}  // namespace qrl::internal

// The module's entry points, found by name (dlsym) by stiffness/distributed_stiffness.cpp, built
// from the same sources: the C++ types and exceptions pass between the two as within one program.
extern "C" __attribute__((visibility("default"))) void qrl_petsc_static_stiffness(
    const qrl::QrlParameters* lattice, int realization, const qrl::StaticOptions* options,
    qrl::internal::SpringCounts* springs, qrl::StiffnessResult* result) {
  *result = qrl::internal::solve_across_ranks(*lattice, realization, *options, springs);
}

// Ends PETSc (PetscFinalize, which ends MPI too where PETSc started it) if it was started.
extern "C" __attribute__((visibility("default"))) void qrl_petsc_finalize() {
  PetscBool started = PETSC_FALSE, finished = PETSC_FALSE;
  PetscInitialized(&started);
  PetscFinalized(&finished);
  if (started && !finished) PetscFinalize();
}
