#include "linalg/cholmod_factor.hpp"

#include <cholmod.h>

#include <dlfcn.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <string>

#include "common/text.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {


// A non-owning CHOLMOD view of an Eigen compressed column-major matrix (upper triangle stored).
cholmod_sparse view_upper(const Eigen::SparseMatrix<double>& m) {
  cholmod_sparse a{};
  a.nrow = static_cast<size_t>(m.rows());
  a.ncol = static_cast<size_t>(m.cols());
  a.nzmax = static_cast<size_t>(m.nonZeros());
  a.p = const_cast<int*>(m.outerIndexPtr());
  a.i = const_cast<int*>(m.innerIndexPtr());
  a.x = const_cast<double*>(m.valuePtr());
  a.stype = 1;  // symmetric, upper triangle
  a.itype = CHOLMOD_INT;
  a.xtype = CHOLMOD_REAL;
  a.dtype = CHOLMOD_DOUBLE;
  a.sorted = 1;
  a.packed = 1;
  return a;
}

// CHOLMOD's supernodal kernels run through BLAS, and a threaded OpenBLAS splits its sums by
// thread count: results would then differ in the last bits between machines and runs with other
// thread settings. qrl keeps BLAS on one thread (its own parallelism is over realizations and
// rows, both thread-count independent). Looked up at run time, so any BLAS links.
void keep_blas_single_threaded() {
  static std::once_flag once;
  std::call_once(once, [] {
    using SetThreads = void (*)(int);
    if (auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
  });
}

// CHOLMOD's supernodal factorisation runs some loops with a fixed num_threads(4) clause
// (CHOLMOD_OMP_NUM_THREADS), whatever omp_set_num_threads said: a caller limited to fewer threads
// (qrl-stiffness --threads 1) would still get four. Those loops copy and scatter entries, each
// iteration its own, so their thread count does not change any result. While one of these objects
// calls CHOLMOD on a thread allowed fewer than four, no OpenMP region there may go parallel.
class OpenMpThreadCap {
 public:
  OpenMpThreadCap() : saved_(omp_get_max_active_levels()) {
    if (omp_get_max_threads() < kCholmodThreads) omp_set_max_active_levels(0);
  }
  ~OpenMpThreadCap() { omp_set_max_active_levels(saved_); }
  OpenMpThreadCap(const OpenMpThreadCap&) = delete;
  OpenMpThreadCap& operator=(const OpenMpThreadCap&) = delete;

 private:
  static constexpr int kCholmodThreads = 4;
  int saved_;
};

// OpenBLAS keeps the buffers it took for later calls: a thread that has called BLAS once needs none.
thread_local bool blas_buffer_taken = false;

[[noreturn]] void throw_failure(const std::string& stage, int status, size_t unknowns) {
  if (status == CHOLMOD_OUT_OF_MEMORY)
    throw OutOfMemory("CHOLMOD ran out of memory in the " + stage + " of " +
                      std::to_string(unknowns) + " unknowns");
  if (status == CHOLMOD_TOO_LARGE)
    throw OutOfMemory("CHOLMOD's " + stage + " of " + std::to_string(unknowns) +
                      " unknowns is too large for its integer sizes");
  throw SolverFailure("CHOLMOD " + stage + " failed (status " + std::to_string(status) + ")");
}

// METIS keeps its random-number state in a global: two orderings computed at once (realizations
// on several threads) disturb each other and give other, equally valid, orderings — and other
// round-off. One analysis at a time keeps the ordering a function of the matrix alone.
std::mutex analysis_mutex;

void start_common(cholmod_common& c, Ordering ordering) {
  cholmod_start(&c);
  c.print = 0;  // qrl reports failures itself
  c.supernodal = CHOLMOD_SUPERNODAL;
  c.nmethods = 1;
  c.method[0].ordering = ordering == Ordering::amd ? CHOLMOD_AMD : CHOLMOD_METIS;
  c.postorder = 1;
}

cholmod_factor* analyse(cholmod_sparse& a, cholmod_common& c) {
  const std::lock_guard<std::mutex> lock(analysis_mutex);
  return cholmod_analyze(&a, &c);
}

// What the numeric factor of an analysed L will hold: a supernodal factor xsize values and ssize
// row indices (known from the analysis), a simplicial one lnz values and row indices.
double factor_storage_bytes(const cholmod_factor& L, const cholmod_common& c) {
  return L.is_super ? 8.0 * static_cast<double>(L.xsize) + sizeof(int) * static_cast<double>(L.ssize)
                    : 12.0 * c.lnz;
}

}  // namespace

FactorSize analyse_factor_size(const Eigen::SparseMatrix<double>& upper, Ordering ordering) {
  if (!upper.isCompressed()) throw SolverFailure("internal: CHOLMOD needs a compressed matrix");
  const OpenMpThreadCap cap;
  cholmod_common c{};
  start_common(c, ordering);
  cholmod_sparse a = view_upper(upper);
  cholmod_factor* L = analyse(a, c);
  if (!L || c.status < CHOLMOD_OK) {
    const int status = c.status;
    if (L) cholmod_free_factor(&L, &c);
    cholmod_finish(&c);
    throw_failure("analysis", status, static_cast<size_t>(upper.rows()));
  }
  const FactorSize size{c.lnz, factor_storage_bytes(*L, c)};
  cholmod_free_factor(&L, &c);
  cholmod_finish(&c);
  return size;
}

// OpenBLAS (0.3.x, x86-64) takes a 128 MiB buffer (BUFFER_SIZE, 32 << 22) for each thread on its
// first BLAS call, and when that allocation fails it retries forever (blas_memory_alloc), at full
// CPU. So the memory is probed by reserving it (untouched, so nothing becomes resident) and
// releasing it at once, and OpenBLAS is then made to take its buffer at once, by a 1 × 1 dpotrf:
// the solver's own allocations before its first BLAS call (Ceres's, PETSc's) could otherwise leave
// too little for it. Under an address-space limit (ulimit -v) this turns the hang into a message;
// without one it costs a mapping and an unmapping. Looked up at run time, as any BLAS links.
void require_blas_memory(double bytes, const std::string& what) {
  constexpr double kBlasBufferBytes = 134217728.0 + 4096.0;
  const double total = bytes + (blas_buffer_taken ? 0.0 : kBlasBufferBytes);
  void* probe = total < 9e18 ? std::malloc(static_cast<size_t>(total)) : nullptr;
  if (probe == nullptr)
    throw OutOfMemory(what + " needs ~" + std::to_string(static_cast<long long>(total / 1048576.0)) +
                      " MiB (with BLAS's buffer), which could not be allocated");
  std::free(probe);
  if (blas_buffer_taken) return;
  using Potrf = void (*)(const char*, const int*, double*, const int*, int*);
  if (auto potrf = reinterpret_cast<Potrf>(dlsym(RTLD_DEFAULT, "dpotrf_"))) {
    const char lower = 'L';
    const int one = 1;
    double entry = 1;
    int info = 0;
    potrf(&lower, &one, &entry, &one, &info);
  }
  blas_buffer_taken = true;
}

struct CholmodFactor::State {
  cholmod_common common{};
  cholmod_common second{};    // the workspace of solve_in_halves' second half
  bool second_started = false;
  cholmod_factor* factor = nullptr;
  std::vector<int> position;  // position[row of A] = its row in the permuted factor (modify)
};

CholmodFactor::CholmodFactor(const Eigen::SparseMatrix<double>& upper, Ordering ordering)
    : state_(std::make_unique<State>()) {
  if (!upper.isCompressed()) throw SolverFailure("internal: CHOLMOD needs a compressed matrix");
  keep_blas_single_threaded();
  const OpenMpThreadCap cap;
  const auto n = static_cast<size_t>(upper.rows());
  cholmod_common& c = state_->common;
  start_common(c, ordering);

  cholmod_sparse a = view_upper(upper);
  auto start = std::chrono::steady_clock::now();
  state_->factor = analyse(a, c);
  stats_.analyse_seconds = seconds_since(start);
  if (!state_->factor || c.status < CHOLMOD_OK) {
    const int status = c.status;
    if (state_->factor) cholmod_free_factor(&state_->factor, &c);
    cholmod_finish(&c);
    throw_failure("analysis", status, n);
  }
  stats_.ordering = c.method[c.selected].ordering == CHOLMOD_METIS ? "metis" : "amd";

  try {
    require_blas_memory(factor_storage_bytes(*state_->factor, c),
                        "the Cholesky factor of " + std::to_string(n) + " unknowns");
  } catch (...) {
    cholmod_free_factor(&state_->factor, &c);
    cholmod_finish(&c);
    throw;
  }

  start = std::chrono::steady_clock::now();
  cholmod_factorize(&a, state_->factor, &c);
  stats_.factorize_seconds = seconds_since(start);
  // Out of memory first: a factorisation cut short may also report a minor below n.
  if (c.status != CHOLMOD_NOT_POSDEF && c.status < CHOLMOD_OK) {
    const int status = c.status;
    cholmod_free_factor(&state_->factor, &c);
    cholmod_finish(&c);
    throw_failure("factorisation", status, n);
  }
  if (c.status == CHOLMOD_NOT_POSDEF || state_->factor->minor < n) {
    const size_t minor = state_->factor->minor;
    cholmod_free_factor(&state_->factor, &c);
    cholmod_finish(&c);
    throw UnstableLattice("the Hessian is not positive definite (Cholesky breaks down at unknown " +
                          std::to_string(minor) + " of " + std::to_string(n) +
                          "): the lattice is mechanically unstable or floppy");
  }
  cholmod_start(&state_->second);
  state_->second.print = 0;
  state_->second_started = true;
  stats_.rcond = cholmod_rcond(state_->factor, &c);
  stats_.factor_nonzeros = c.lnz;
  stats_.flops = c.fl;
  stats_.peak_memory_bytes = static_cast<double>(c.memory_usage);
}

CholmodFactor::~CholmodFactor() {
  if (state_->factor) cholmod_free_factor(&state_->factor, &state_->common);
  if (state_->second_started) cholmod_finish(&state_->second);
  cholmod_finish(&state_->common);
}

void CholmodFactor::modify(const std::vector<std::pair<int, double>>& entries, bool update) {
  cholmod_common& c = state_->common;
  cholmod_factor* L = state_->factor;
  const auto n = static_cast<int>(L->n);
  if (state_->position.empty()) {
    state_->position.resize(L->n);
    const int* perm = static_cast<const int*>(L->Perm);
    for (int k = 0; k < n; ++k) state_->position[static_cast<size_t>(perm[k])] = k;
  }
  // cholmod_updown expects c permuted as the factor (P·c), its rows sorted.
  std::vector<std::pair<int, double>> permuted;
  permuted.reserve(entries.size());
  for (const auto& [row, value] : entries) {
    if (row < 0 || row >= n) throw SolverFailure("internal: rank-one modification outside the matrix");
    permuted.emplace_back(state_->position[static_cast<size_t>(row)], value);
  }
  std::sort(permuted.begin(), permuted.end());
  std::vector<int> p{0, static_cast<int>(permuted.size())}, i;
  std::vector<double> x;
  for (const auto& [row, value] : permuted) i.push_back(row), x.push_back(value);
  cholmod_sparse column{};
  column.nrow = L->n;
  column.ncol = 1;
  column.nzmax = permuted.size();
  column.p = p.data();
  column.i = i.data();
  column.x = x.data();
  column.stype = 0;
  column.itype = CHOLMOD_INT;
  column.xtype = CHOLMOD_REAL;
  column.dtype = CHOLMOD_DOUBLE;
  column.sorted = 1;
  column.packed = 1;
  const OpenMpThreadCap cap;
  const int ok = cholmod_updown(update ? 1 : 0, &column, L, &c);
  if (!ok || c.status < CHOLMOD_OK) throw_failure("rank-one modification", c.status, L->n);
  // cholmod_updown does not flag a downdate that leaves A indefinite (it computes an LDLᵀ with a
  // pivot ≤ 0 and says CHOLMOD_OK: tests/linalg/cholmod_factor_test.cpp): A is positive definite
  // exactly when every pivot D_j, the first entry of column j of the simplicial LDLᵀ factor it
  // leaves, is positive. O(n), against the downdate's O(reach · column).
  bool definite = c.status != CHOLMOD_NOT_POSDEF;
  if (!update && L->is_super == 0 && L->is_ll == 0) {
    const int* Lp = static_cast<const int*>(L->p);
    const double* Lx = static_cast<const double*>(L->x);
    for (int j = 0; j < n && definite; ++j) definite = Lx[Lp[j]] > 0;
  }
  if (!definite) throw UnstableLattice("the Hessian is not positive definite after a rank-one downdate");
}

Eigen::MatrixXd CholmodFactor::solve_with(const Eigen::MatrixXd& rhs, void* workspace) const {
  cholmod_common& c = *static_cast<cholmod_common*>(workspace);
  cholmod_dense b{};
  b.nrow = static_cast<size_t>(rhs.rows());
  b.ncol = static_cast<size_t>(rhs.cols());
  b.nzmax = b.nrow * b.ncol;
  b.d = b.nrow;
  b.x = const_cast<double*>(rhs.data());
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, state_->factor, &b, &c);
  if (!x) throw_failure("solve", c.status, b.nrow);
  Eigen::MatrixXd out =
      Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x), rhs.rows(), rhs.cols());
  cholmod_free_dense(&x, &c);
  return out;
}

Eigen::MatrixXd CholmodFactor::solve(const Eigen::MatrixXd& rhs) const {
  const OpenMpThreadCap cap;
  return solve_with(rhs, &state_->common);
}

Eigen::MatrixXd CholmodFactor::solve_in_halves(const Eigen::MatrixXd& rhs) const {
  const Eigen::Index m = rhs.cols(), half = m / 2;
  if (m < 2) return solve(rhs);
  Eigen::MatrixXd out(rhs.rows(), m);
  // Half h: columns [first, first + count), solved with workspace h; an exception is kept for the
  // caller (none may leave a parallel region).
  std::exception_ptr error[2];
  auto solve_half = [&](int h) {
    const Eigen::Index first = h == 0 ? 0 : half, count = h == 0 ? half : m - half;
    try {
      out.middleCols(first, count) =
          solve_with(rhs.middleCols(first, count), h == 0 ? &state_->common : &state_->second);
    } catch (...) {
      error[h] = std::current_exception();
    }
  };
  if (omp_in_parallel() || omp_get_max_threads() < 2) {
    const OpenMpThreadCap cap;
    solve_half(0);
    solve_half(1);
  } else {
    // Each half with its own CHOLMOD workspace on the one (read-only) factor. No OpenMpThreadCap
    // here: it sets a process-wide OpenMP setting, which two threads must not save and restore
    // at once (and a region nested in this one does not go parallel anyway).
#pragma omp parallel for num_threads(2) schedule(static, 1)
    for (int h = 0; h < 2; ++h) solve_half(h);
  }
  for (const auto& e : error)
    if (e) std::rethrow_exception(e);
  return out;
}

}  // namespace qrl::internal
