#pragma once
// One quasi-random lattice solved across MPI ranks with PETSc (issue 17, `--solver petsc`).
//
// Each rank takes its slab of the lattice (stiffness/lattice_partition.hpp: the serial lattice's
// sites and springs, split by owner; no rank holds the whole network's springs or H). H (particle
// 0 fixed, as the serial path) and Ξ are assembled from the owned springs into PETSc objects, the
// six strain columns solved by CG preconditioned by smoothed-aggregation algebraic multigrid
// (PCGAMG), and C evaluated in the energy form (mechanics' relaxed_stiffness over each rank's owned
// springs, summed over the ranks in rank order), with the serial path's error evidence. PETSc is
// in a module of its own, loaded on the first call (stiffness/petsc_module/), which registers the
// module's PetscFinalize with run_before_mpi_ends (parallel/ranks.hpp): RankSession's end runs it.

#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::internal {

// The lattice's spring counts, summed over the ranks.
struct SpringCounts {
  long bonds = 0, angles = 0;
};

// Collective over MPI_COMM_WORLD: every rank calls it with the same arguments and gets the same
// result (rank 0's, broadcast). Starts PETSc on first use (and MPI with it when the process was not
// started by an MPI launcher: then it runs as one rank). Supports Components::all only (cubic is
// refused with qrl::InvalidInput). Throws what static_stiffness throws for the same lattice:
// qrl::InvalidInput, qrl::UnstableLattice, qrl::SolverFailure (the estimated error above the
// promise is never returned); qrl::InvalidInput in a build without PETSc or when its module cannot
// be loaded. *springs (when given) gets the spring counts.
StiffnessResult distributed_static_stiffness(const QrlParameters& lattice, int realization,
                                             const StaticOptions& options, SpringCounts* springs = nullptr);

}  // namespace qrl::internal
