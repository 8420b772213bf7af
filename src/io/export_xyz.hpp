#pragma once
// A network's particles as extended XYZ (read by OVITO, ASE, ...):
//   N
//   Lattice="Lx 0 0 0 Ly 0 0 0 Lz" Origin="0 0 0" Properties=species:S:1:pos:R:3:coordination:I:1 pbc="T T T"
//   X x y z coordination          (N lines, particles in the network's order)
// Species is "X" for every particle (an unnamed type; ASE reads it as atomic number 0);
// coordination is the particle's number of bonds (linear springs), written when asked for.
// Positions with round-trip precision (%.17g). Bonds themselves are not part of the format:
// OVITO recreates them with its "Create bonds" modifier (cutoff a_cut), or use the VTK export.
#include <iosfwd>

#include "qrl/network.hpp"

namespace qrl::internal {

// Throws qrl::InvalidInput if the network fails qrl::validate.
void write_extended_xyz(std::ostream& out, const Network& network, bool coordination = true);

}  // namespace qrl::internal
