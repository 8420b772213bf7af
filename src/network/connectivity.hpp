#pragma once
// Whether the springs hold every particle at all, whatever their stiffnesses: checks on the
// network's graph that refuse a floppy lattice before any solver runs (the same answer for every
// solver, where a factorisation would say "not positive definite" and CG would average over the
// zero modes).
#include "qrl/network.hpp"

namespace qrl::internal {

// Throws qrl::UnstableLattice when a particle is touched by fewer than three springs (bonds and
// angle springs counted together): it can move normal to them at no energy cost.
void require_coordination(const Network& network);

// Throws qrl::UnstableLattice, naming the parts' sizes, when the springs join the particles into
// more than one connected part: the parts move against each other at no energy cost.
void require_connected(const Network& network);

}  // namespace qrl::internal
