#pragma once
// The files of a fracture run (qrl/fracture.hpp): the event table as CSV and the broken bonds as
// legacy VTK, so that ParaView shows the crack.
#include <ostream>

#include "qrl/fracture.hpp"
#include "qrl/network.hpp"

namespace qrl::internal {

// Columns, in this order: event,bond,i,j,load,strain_m,stress_m,modulus,springs_removed,rattlers,
// residual — `bond` the index in the network's bond list (the file's order with --network), `load`
// the load factor (s or e), strain_m = m·ε·m and stress_m = m·σ·m at the event before the break,
// `modulus` the modulus along m before it. Numbers in round-trip precision (%.17g).
void write_fracture_events_csv(std::ostream& out, const FractureResult& result);

// POLYDATA: one line per broken bond, from particle i to the minimum image of j (so a bond across
// the periodic boundary is drawn whole, beside the box), with cell data `event` (when it broke)
// and `load` (the load factor then), and point data `particle`.
void write_broken_bonds_vtk(std::ostream& out, const Network& network, const FractureResult& result);

}  // namespace qrl::internal
