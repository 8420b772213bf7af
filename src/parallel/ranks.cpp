#include "parallel/ranks.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#ifdef QRL_HAVE_MPI
#include <mpi.h>
#endif

namespace qrl::internal {

namespace {

#ifdef QRL_HAVE_MPI
bool mpi_running() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  return initialized && !finalized;
}

void check(int status, const char* what) {
  if (status != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

// MPI_COMM_WORLD's size or this process's rank in it; `alone` without MPI running.
int world(int (*query)(MPI_Comm, int*), int alone) {
  int value = alone;
  if (mpi_running()) query(MPI_COMM_WORLD, &value);
  return value;
}

// every_rank_fails_within's communicator, made and freed by the RankSession that started MPI.
MPI_Comm failure_comm = MPI_COMM_NULL;

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}
#endif

}  // namespace

#ifdef QRL_HAVE_MPI
int rank_count() { return world(MPI_Comm_size, 1); }
int this_rank() { return world(MPI_Comm_rank, 0); }
#else
int rank_count() { return 1; }
int this_rank() { return 0; }
#endif

std::vector<std::string> all_gather(const std::string& mine) {
  const int P = rank_count();
  if (P == 1) return {mine};
#ifdef QRL_HAVE_MPI
  // Sizes first (as 64-bit counts), then the bytes in pieces of at most 1 GiB, because MPI counts
  // are int.
  const long long size = static_cast<long long>(mine.size());
  std::vector<long long> sizes(static_cast<size_t>(P));
  check(MPI_Allgather(&size, 1, MPI_LONG_LONG, sizes.data(), 1, MPI_LONG_LONG, MPI_COMM_WORLD), "Allgather");
  std::vector<std::string> out(static_cast<size_t>(P));
  for (int r = 0; r < P; ++r) out[static_cast<size_t>(r)].resize(static_cast<size_t>(sizes[static_cast<size_t>(r)]));
  constexpr long long kPiece = 1LL << 30;
  for (int r = 0; r < P; ++r) {
    std::string& text = out[static_cast<size_t>(r)];
    if (r == this_rank()) text = mine;
    for (long long at = 0; at < sizes[static_cast<size_t>(r)]; at += kPiece) {
      const int n = static_cast<int>(std::min(kPiece, sizes[static_cast<size_t>(r)] - at));
      check(MPI_Bcast(&text[static_cast<size_t>(at)], n, MPI_CHAR, r, MPI_COMM_WORLD), "Bcast");
    }
  }
  return out;
#else
  return {mine};
#endif
}

std::string broadcast_from_root(const std::string& text) {
  if (rank_count() == 1) return text;
  return all_gather(this_rank() == 0 ? text : std::string())[0];
}

void sum_over_ranks(double* values, int count) {
  const int P = rank_count();
  if (P == 1 || count == 0) return;
#ifdef QRL_HAVE_MPI
  // Gathered and added in rank order on every rank, not MPI_Allreduce, whose order of additions
  // the MPI library chooses.
  std::vector<double> all(static_cast<size_t>(count) * static_cast<size_t>(P));
  check(MPI_Allgather(values, count, MPI_DOUBLE, all.data(), count, MPI_DOUBLE, MPI_COMM_WORLD), "Allgather");
  for (int i = 0; i < count; ++i) {
    double sum = 0;
    for (int r = 0; r < P; ++r) sum += all[static_cast<size_t>(r) * static_cast<size_t>(count) + static_cast<size_t>(i)];
    values[i] = sum;
  }
#else
  (void)values;
#endif
}

void abort_all_ranks(int exit_code) {
#ifdef QRL_HAVE_MPI
  if (mpi_running() && rank_count() > 1) MPI_Abort(MPI_COMM_WORLD, exit_code);
#endif
  std::exit(exit_code);
}

bool every_rank_fails_within(double seconds) {
  if (rank_count() == 1) return true;
#ifdef QRL_HAVE_MPI
  if (failure_comm == MPI_COMM_NULL) return false;
  MPI_Request request = MPI_REQUEST_NULL;
  if (MPI_Ibarrier(failure_comm, &request) != MPI_SUCCESS) return false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int done = 0;
  while (MPI_Test(&request, &done, MPI_STATUS_IGNORE) == MPI_SUCCESS && !done &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return done != 0;
#else
  (void)seconds;
  return false;
#endif
}

RankSession::RankSession(int* argc, char*** argv) {
#ifdef QRL_HAVE_MPI
  if (!launched_by_mpi() || mpi_running()) return;
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "Init_thread");
  started_ = true;
  check(MPI_Comm_dup(MPI_COMM_WORLD, &failure_comm), "Comm_dup");
#else
  (void)argc, (void)argv;
#endif
}

namespace {
std::vector<void (*)()>& clean_ups() {
  static std::vector<void (*)()> registered;
  return registered;
}
}  // namespace

void run_before_mpi_ends(void (*clean_up)()) { clean_ups().push_back(clean_up); }

void finalize_ranks() {
  auto& registered = clean_ups();
  while (!registered.empty()) {
    void (*clean_up)() = registered.back();
    registered.pop_back();
    clean_up();
  }
}

RankSession::~RankSession() {
  finalize_ranks();
#ifdef QRL_HAVE_MPI
  if (started_ && mpi_running()) {
    if (failure_comm != MPI_COMM_NULL) MPI_Comm_free(&failure_comm);
    MPI_Finalize();
  }
#else
  (void)started_;  // never set without MPI
#endif
}

int ranks_on_this_machine() {
  if (rank_count() == 1) return 1;
  int local = 1;
  for (const char* name : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS"})
    if (const char* value = std::getenv(name)) local = std::max(local, std::atoi(value));
  return local;
}

int cores_per_rank() {
  const int hardware = std::max(1u, std::thread::hardware_concurrency());
  return std::max(1, hardware / ranks_on_this_machine());
}

}  // namespace qrl::internal
