#pragma once
// The MPI ranks this process runs among (issue 17). Without MPI — not built with it, or not started
// by an MPI launcher — the process is rank 0 of 1 and every function here is trivial. The library
// never starts MPI itself: the tools do (RankSession, in their main()), and a program that links
// qrl may; qrl then uses MPI_COMM_WORLD. Collective calls are made from the calling thread only
// (MPI_THREAD_FUNNELED).
#include <string>
#include <vector>

namespace qrl::internal {

int rank_count();  // ≥ 1
int this_rank();   // 0 … rank_count() − 1

// Collective: every rank's `mine`, by rank.
std::vector<std::string> all_gather(const std::string& mine);

// Collective: rank 0's `text` on every rank.
std::string broadcast_from_root(const std::string& text);

// Collective: the sum over ranks (ranks add in rank order, so every rank gets the same bits).
void sum_over_ranks(double* values, int count);

// Stops every rank of the run with this exit code (MPI_Abort), or exits this process when it is
// the only one.
[[noreturn]] void abort_all_ranks(int exit_code);

// The mark of an error that every rank of the run raised together, with the same message (a
// study's failure, shared by the gather of its results): each rank can then end normally with
// that error's exit code. Any other error on one rank must stop all of them (abort_all_ranks), or
// the others would wait for it for ever.
class SharedAcrossRanks {
 public:
  virtual ~SharedAcrossRanks() = default;
};
template <class E>
class Shared : public E, public SharedAcrossRanks {
 public:
  using E::E;
};

// Whether every rank of the run calls this within `seconds`: true when all of them met a failure
// (the same refusal of the command line, say, before any collective call), false when some rank
// did not come (this one failed alone, and the others may be waiting for it in a collective
// call). A barrier on a communicator of its own (RankSession's), so it matches no other call;
// false without a RankSession that started MPI. One rank: true.
bool every_rank_fails_within(double seconds);

// Starts MPI for the lifetime of the object when the process was started by an MPI launcher
// (mpirun / mpiexec: OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK in the environment), and ends it
// (MPI_Finalize) when destroyed. Elsewhere, or in a build without MPI, it does nothing, so a tool
// started from a shell neither pays for nor depends on MPI.
class RankSession {
 public:
  RankSession(int* argc, char*** argv);
  ~RankSession();
  RankSession(const RankSession&) = delete;
  RankSession& operator=(const RankSession&) = delete;

 private:
  bool started_ = false;
};

// Registers a clean-up that must run while MPI is still up (PETSc's PetscFinalize): run, in the
// reverse order of registration, by finalize_ranks().
void run_before_mpi_ends(void (*clean_up)());

// Runs the registered clean-ups once (PetscFinalize also ends MPI where PETSc started it, in a
// program not started by a launcher). Called by ~RankSession, before its MPI_Finalize; a program
// without a RankSession that ran a distributed solve calls it before it ends.
void finalize_ranks();

// The ranks of this run on this machine (OMPI_COMM_WORLD_LOCAL_SIZE / MPI_LOCALNRANKS; 1 with one
// rank), and the cores each may use when the user asked for all (threads = 0): the machine's,
// shared evenly among them, at least 1.
int ranks_on_this_machine();
int cores_per_rank();

}  // namespace qrl::internal
