// --threads T holds inside the solvers: OpenMP on a worker is limited to its share, and CHOLMOD's
// own fixed four-thread loops do not start threads on a thread limited to fewer.
#include <gtest/gtest.h>
#include <omp.h>

#include <filesystem>
#include <mutex>
#include <vector>

#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "support/lattices.hpp"

namespace {

using qrl::test::lattice;
// Threads of this process now (OpenMP's pool threads stay once started).
long thread_count() {
  long n = 0;
  for ([[maybe_unused]] const auto& task : std::filesystem::directory_iterator("/proc/self/task")) ++n;
  return n;
}

TEST(SolverThreads, CholmodOnOneThreadStartsNoThreads) {
  qrl::limit_solver_threads(1);
  // N = 6: CHOLMOD factorises 2589 unknowns, with supernodes large enough for its parallel loops.
  const qrl::Network network = qrl::make_quasi_random_network(lattice(6), 0);
  qrl::StaticOptions options;
  options.solver = qrl::LinearSolver::cholmod;
  const long before = thread_count();
  const qrl::StiffnessResult r = qrl::static_stiffness(network, options);
  EXPECT_EQ(r.diagnostics.solver, "cholmod");
  EXPECT_EQ(thread_count(), before);
  // Two-level CG factorises its coarse problem with CHOLMOD too.
  options.solver = qrl::LinearSolver::cg;
  qrl::static_stiffness(network, options);
  EXPECT_EQ(thread_count(), before);
}

TEST(SolverThreads, EnsembleWorkersGetTheirShare) {
  for (const int threads : {1, 2, 4}) {
    qrl::EnsembleOptions options;
    options.lattice = lattice(3);
    options.realizations = 2;
    options.threads = threads;
    std::mutex mutex;
    std::vector<int> seen;
    // Progress runs on the worker that finished the realization.
    options.progress = [&](const std::string&) {
      const std::lock_guard<std::mutex> lock(mutex);
      seen.push_back(omp_get_max_threads());
    };
    qrl::run_ensemble(options);
    ASSERT_EQ(seen.size(), 2u);
    for (const int s : seen) EXPECT_EQ(s, std::max(1, threads / 2)) << "threads " << threads;
  }
}

TEST(SolverThreads, LimitBelowOneIsRefused) {
  EXPECT_THROW(qrl::limit_solver_threads(0), qrl::InvalidInput);
}

}  // namespace
