#include "network/connectivity.hpp"

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "network/disjoint_sets.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

// A particle that fewer than three springs (bonds or angle springs) touch has a zero-energy mode
// whatever the stiffnesses: each spring adds one direction k·g⊗g to its 3×3 block, so moving it
// normal to those ≤ 2 directions, all else fixed, costs nothing. Floppy, whatever a solver says.
void require_coordination(const Network& network) {
  std::vector<int> count(static_cast<size_t>(network.particle_count()), 0);
  for (const auto& b : network.bonds()) {
    ++count[static_cast<size_t>(b.i)];
    ++count[static_cast<size_t>(b.j)];
  }
  for (const auto& a : network.angles()) {
    ++count[static_cast<size_t>(a.vertex)];
    ++count[static_cast<size_t>(a.arm1)];
    ++count[static_cast<size_t>(a.arm2)];
  }
  const long floppy = std::count_if(count.begin(), count.end(), [](int c) { return c < 3; });
  if (floppy > 0) {
    const int min_count = *std::min_element(count.begin(), count.end());
    throw UnstableLattice(std::to_string(floppy) + " of " + std::to_string(count.size()) +
                          " particles are held by fewer than 3 springs (the fewest: " +
                          std::to_string(min_count) +
                          "), so the lattice is floppy: each can move normal to its springs at no "
                          "energy cost. Raise the cutoff a_cut or lower k_dev.");
  }
}

// Particles joined by springs, as a graph: more than one connected part means parts that move
// against each other at no energy cost (a zero mode whatever the stiffnesses), which CHOLMOD
// refuses as a singular H and CG would silently average over. Refused alike for every solver.
void require_connected(const Network& network) {
  internal::DisjointSets joined(network.particle_count());
  for (const auto& b : network.bonds()) joined.join(b.i, b.j);
  for (const auto& a : network.angles()) {
    joined.join(a.vertex, a.arm1);
    joined.join(a.vertex, a.arm2);
  }
  std::vector<int> parts;
  for (const auto& part : joined.sets()) parts.push_back(static_cast<int>(part.size()));
  if (parts.size() <= 1) return;
  std::sort(parts.begin(), parts.end(), std::greater<int>());
  std::string sizes;
  for (size_t k = 0; k < std::min<size_t>(parts.size(), 5); ++k)
    sizes += (k ? ", " : "") + std::to_string(parts[k]);
  if (parts.size() > 5) sizes += ", …";
  throw UnstableLattice("the network falls apart into " + std::to_string(parts.size()) +
                        " parts not joined by any spring (particles per part: " + sizes +
                        "), so the lattice is floppy: the parts move against each other at no "
                        "energy cost");
}

}  // namespace qrl::internal
