#pragma once
// The worker pool of the studies that run many independent solves (realizations, directions):
// every index once, results placed by index, so that they do not depend on the thread count.
#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

#include "qrl/ensemble.hpp"

namespace qrl::internal {

// Runs work(k) for k = 0 … count − 1 on min(count, threads) workers (threads 0: all cores; the
// calling thread is one of them), the threads beyond one per index going to the solver inside
// each (limit_solver_threads). work must write its result by k. After the first failure the
// indices not yet started are skipped. Returns each index's exception (null where it succeeded
// or was skipped), for the caller to rethrow the lowest.
template <class Work>
std::vector<std::exception_ptr> run_indexed(int count, int threads, Work work) {
  const int hardware = std::max(1u, std::thread::hardware_concurrency());
  const int total = threads > 0 ? threads : hardware;
  const int workers = std::max(1, std::min(count, total));
  const int inner_threads = std::max(1, total / workers);
  std::vector<std::exception_ptr> errors(static_cast<size_t>(std::max(0, count)));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  auto worker = [&] {
    limit_solver_threads(inner_threads);
    for (int k = next++; k < count && !failed; k = next++) {
      try {
        work(k);
      } catch (...) {
        errors[static_cast<size_t>(k)] = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return errors;
}

}  // namespace qrl::internal
