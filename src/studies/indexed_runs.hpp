#pragma once
// The worker pool of the studies that run many independent solves (realizations, directions):
// every index once, results placed by index, so that they do not depend on the thread count, nor
// (run_indexed_over_ranks) on the number of MPI ranks they are spread over.
#include <algorithm>
#include <atomic>
#include <exception>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "common/bytes.hpp"
#include "parallel/ranks.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

// Runs work(k) for k = 0 … count − 1 on min(count, threads) workers (threads 0: all cores; the
// calling thread is one of them), the threads beyond one per index going to the solver inside
// each (limit_solver_threads). work must write its result by k. After the first failure the
// indices not yet started are skipped. Returns each index's exception (null where it succeeded
// or was skipped), for the caller to rethrow the lowest.
template <class Work>
std::vector<std::exception_ptr> run_indexed(int count, int threads, Work work) {
  // threads 0: the cores of this rank (all of the machine's when there is one rank).
  const int total = threads > 0 ? threads : cores_per_rank();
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

// An index's failure as bytes (its kind and message) and back, as the same kind of qrl error marked
// Shared (parallel/ranks.hpp): after the gather every rank holds it and throws it alike.
enum class FailureKind : int { invalid_input = 1, unstable_lattice, solver_failure, interrupted, out_of_memory, other };

inline void put_failure(ByteWriter& out, const std::exception_ptr& error) {
  const auto put = [&out](FailureKind kind, const char* message) {
    out.put(kind);
    out.put(std::string(message));
  };
  try {
    std::rethrow_exception(error);
  } catch (const InvalidInput& e) {
    put(FailureKind::invalid_input, e.what());
  } catch (const UnstableLattice& e) {
    put(FailureKind::unstable_lattice, e.what());
  } catch (const SolverFailure& e) {
    put(FailureKind::solver_failure, e.what());
  } catch (const Interrupted& e) {
    put(FailureKind::interrupted, e.what());
  } catch (const std::bad_alloc& e) {
    put(FailureKind::out_of_memory, e.what());
  } catch (const std::exception& e) {
    put(FailureKind::other, e.what());
  }
}

inline std::exception_ptr get_failure(ByteReader& in) {
  FailureKind kind = FailureKind::other;
  std::string message;
  in.get(kind);
  in.get(message);
  switch (kind) {
    case FailureKind::invalid_input: return std::make_exception_ptr(Shared<InvalidInput>(message));
    case FailureKind::unstable_lattice: return std::make_exception_ptr(Shared<UnstableLattice>(message));
    case FailureKind::solver_failure: return std::make_exception_ptr(Shared<SolverFailure>(message));
    case FailureKind::interrupted: return std::make_exception_ptr(Shared<Interrupted>(message));
    case FailureKind::out_of_memory: return std::make_exception_ptr(Shared<OutOfMemory>(message));
    case FailureKind::other: break;
  }
  return std::make_exception_ptr(Shared<Error>(message));
}

// run_indexed spread over the MPI ranks (parallel/ranks.hpp): rank r runs the indices k with
// k mod P = r, on its own threads; then every rank's results are gathered on every rank, so that
// all of them go on with the whole study (a calibration's next step, the summaries) and any rank
// could write it. pack(k, writer) writes index k's result, unpack(k, reader) reads it into place,
// and the bytes keep every bit, so the study is the same for any P. An index's failure reaches
// every rank as a Shared error. With one rank this is run_indexed.
template <class Work, class Pack, class Unpack>
std::vector<std::exception_ptr> run_indexed_over_ranks(int count, int threads, Work work, Pack pack,
                                                       Unpack unpack) {
  const int P = rank_count(), rank = this_rank();
  if (P == 1) return run_indexed(count, threads, work);
  std::vector<int> mine;
  for (int k = rank; k < count; k += P) mine.push_back(k);
  std::vector<char> done(mine.size(), 0);  // not done and no error: skipped after a failure
  const auto local_errors = run_indexed(static_cast<int>(mine.size()), threads, [&](int j) {
    work(mine[static_cast<size_t>(j)]);
    done[static_cast<size_t>(j)] = 1;
  });
  enum Status : char { succeeded, failed, skipped };
  ByteWriter out;
  for (size_t j = 0; j < mine.size(); ++j) {
    if (local_errors[j]) {
      out.put(char{failed});
      put_failure(out, local_errors[j]);
    } else if (done[j]) {
      out.put(char{succeeded});
      pack(mine[j], out);
    } else {
      out.put(char{skipped});
    }
  }
  const std::vector<std::string> all = all_gather(out.bytes());
  // Every rank reads every result back, its own too (the same bits), so that all ranks hold the
  // study in the same form.
  std::vector<std::exception_ptr> errors(static_cast<size_t>(std::max(0, count)));
  bool any_skipped = false;
  for (int from = 0; from < P; ++from) {
    ByteReader in(all[static_cast<size_t>(from)]);
    for (int k = from; k < count; k += P) {
      char status = skipped;
      in.get(status);
      if (status == failed)
        errors[static_cast<size_t>(k)] = get_failure(in);
      else if (status == succeeded)
        unpack(k, in);
      else
        any_skipped = true;
    }
  }
  // A rank skips indices only after a failure of its own, which is then in errors.
  if (any_skipped && std::none_of(errors.begin(), errors.end(), [](const auto& e) { return e != nullptr; }))
    throw Shared<Error>("run_indexed_over_ranks: indices skipped without a failure");
  return errors;
}

}  // namespace qrl::internal
