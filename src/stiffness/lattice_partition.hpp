#pragma once
// A quasi-random lattice split among MPI ranks (issue 17, --solver petsc). Every rank replays the
// realization's site stream (quasi_random_sites: 3 doubles per site, the same sites on every rank,
// so the lattice is the serial one for any rank count) and keeps a slab of the box along x: the
// sites it owns and a halo one bond cutoff deep around them. It connects the springs among those
// sites (connect_springs, so pairs, rest values and stiffnesses are the serial network's bit for
// bit) and keeps the springs it owns: a bond by the owner of its lower index, an angle spring by
// the owner of its vertex. No rank holds the whole network's springs.
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "qrl/lattice.hpp"
#include "qrl/network.hpp"

namespace qrl::internal {

// One rank's part of a quasi-random lattice: the slab [r·L/P, (r + 1)·L/P) of the box along x that
// rank r of P owns, and the halo of sites within the bond cutoff of it.
struct RankRegion {
  int ranks = 1, rank = 0;
  Eigen::Vector3d box = Eigen::Vector3d::Zero();
  long sites = 0;              // of the whole lattice
  std::vector<int> owner;      // the rank owning each site (its slab)
  std::vector<int> global_of;  // local index → site, ascending: the owned sites and the halo
  // The local sites with the springs this rank owns, in local indices. Local order is global order,
  // so each spring's i < j and its arms are the serial network's.
  Network network;
  // Per owned site (ascending): the distinct sites coupled to it in H by any spring (its own among
  // them), split into those owned here and elsewhere: H's preallocation. Every spring touching an
  // owned site lies inside the region (a bond's other end is within the cutoff; a triangle's three
  // sides are all shorter than the cutoff), so the counts are complete.
  std::vector<int> coupled_here, coupled_elsewhere;
  int fewest_springs = std::numeric_limits<int>::max();  // springs touching an owned site, at least
};

// This rank's region of realization `realization` (collective only in that every rank calls it).
RankRegion rank_region(const QrlParameters& lattice, int realization);

// The test hook: collective; on rank 0 the network of every site and of the springs that the
// ranks own, gathered (global indices; bonds sorted by (i, j), angle springs by (vertex, arm1,
// arm2)); an empty network on the other ranks.
Network gather_distributed_network(const QrlParameters& lattice, int realization);

}  // namespace qrl::internal
