#pragma once
// A sparse Cholesky factorisation of a symmetric positive definite matrix by CHOLMOD
// (supernodal), used as the exact reference solver.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "qrl/ordering.hpp"

namespace qrl::internal {

struct CholmodStatistics {
  double analyse_seconds = 0, factorize_seconds = 0;
  double rcond = 0;          // CHOLMOD's reciprocal condition estimate (from the factor's diagonal)
  double factor_nonzeros = 0;
  double flops = 0;
  double peak_memory_bytes = 0;
  std::string ordering;      // the ordering CHOLMOD actually used
};

// Throws qrl::OutOfMemory, naming `what`, unless `bytes` and, on a thread that has not called
// BLAS yet, OpenBLAS's buffer (128 MiB) can be allocated now: called before the first BLAS call of
// a solver (CHOLMOD's factorisation, Ceres's, PETSc's multigrid set-up), since OpenBLAS retries a
// failed allocation of its buffer forever.
void require_blas_memory(double bytes, const std::string& what);

// The size of the supernodal factor CHOLMOD would compute for `upper` (as CholmodFactor's
// constructor takes it), from its symbolic analysis alone (ordering and elimination tree; no
// numbers): what a memory estimate asks before a factorisation is tried.
struct FactorSize {
  double entries = 0;  // nonzeros of L (CHOLMOD's lnz)
  double bytes = 0;    // its storage: xsize values (8 bytes) and ssize row indices (4 bytes)
};
FactorSize analyse_factor_size(const Eigen::SparseMatrix<double>& upper, Ordering ordering);

class CholmodFactor {
 public:
  // upper: the upper triangle of a symmetric matrix (compressed, column-major). Throws qrl::UnstableLattice (naming the failing column) if the matrix is not
  // positive definite, qrl::OutOfMemory when the factor cannot be allocated (checked before the
  // factorisation starts, see cholmod_factor.cpp), qrl::SolverFailure on any other CHOLMOD failure.
  CholmodFactor(const Eigen::SparseMatrix<double>& upper, Ordering ordering);
  ~CholmodFactor();
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;

  Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs) const;
  // The same in two fixed halves of the columns, at once on two threads where OpenMP allows two
  // (the coarse solve of linalg/preconditioner's TwoLevel, every CG iteration): the halves are the
  // same whatever the thread count, so the bits are too (solved whole, a different BLAS blocking
  // could round otherwise).
  Eigen::MatrixXd solve_in_halves(const Eigen::MatrixXd& rhs) const;

  // The factor of A + c·cᵀ (update) or A − c·cᵀ (downdate) in place of that of A, by CHOLMOD's
  // rank-one modification (cholmod_updown): cost proportional to the columns of L that c's
  // nonzeros reach, not a refactorisation. `entries` are (row, value) of c in A's numbering, rows
  // distinct. The first call converts a supernodal factor to a simplicial LDLᵀ one (once). Throws
  // qrl::UnstableLattice when a downdate leaves A not positive definite.
  void modify(const std::vector<std::pair<int, double>>& entries, bool update);
  const CholmodStatistics& statistics() const { return stats_; }

 private:
  Eigen::MatrixXd solve_with(const Eigen::MatrixXd& rhs, void* workspace) const;  // workspace: a cholmod_common

  struct State;
  std::unique_ptr<State> state_;
  CholmodStatistics stats_;
};

}  // namespace qrl::internal
