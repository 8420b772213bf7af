#pragma once
// New networks made from a given one, for studies and checks: the same geometry in other units,
// or with some springs stiffer (stiffness contrast: inclusions, composites, damaged springs).
#include <cstddef>
#include <functional>

#include "qrl/network.hpp"

namespace qrl::internal {

// Lengths (box, positions, rest lengths) × length; bond k × stiffness (energy per length²), angle
// k × stiffness·length² (an energy), so that C scales by stiffness/length.
Network scaled_network(const Network& network, double length, double stiffness);

// The bonds `pick(index, bond)` selects get their stiffness × factor; everything else as given.
Network with_stiffened_bonds(const Network& network, double factor,
                             const std::function<bool(std::size_t, const Bond&)>& pick);

// Stiffness contrast as qrl-extreme and the tests probe it: every n-th bond (0, n, 2n, …) × factor
// (a random-like subset: bonds are numbered by particle), or every bond with both ends within
// radius_fraction·(smallest box side) of the box centre × factor (a stiff spherical inclusion).
Network with_every_nth_bond_stiffened(const Network& network, double factor, std::size_t n);
Network with_stiff_inclusion(const Network& network, double factor, double radius_fraction);

}  // namespace qrl::internal
