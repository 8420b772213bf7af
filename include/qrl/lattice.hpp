#pragma once
// Quasi-random lattices (Tsaplin & Kuzkin 2018; conventions §2–3): FCC sites randomly displaced towards
// their octahedral holes, joined by linear springs within a_cut and by angle springs on triangles
// whose sides all lie in (L_min, a_cut). The parameters and sites are in qrl/lattice_parameters.hpp
// (included); this header adds the springs (network layer).
#include <Eigen/Core>
#include <vector>

#include "qrl/lattice_parameters.hpp"  // QrlParameters, validate, lattice_box, quasi_random_sites
#include "qrl/network.hpp"

namespace qrl {

// Rules that join given points into a spring network (conventions §3). All lengths absolute.
struct SpringRules {
  double cutoff = 1.9;       // bonds for pairs with distance < cutoff
  double c_L = 1.0;          // bond stiffness c_L·d/r0
  double d = 1.0;            // reference length in c_L·d/r0 and in c_phi0·(min arm/d)²
  double c_phi0 = 0.0;       // angle stiffness scale (energy per rad²); 0 = no angle springs
  double angle_min = 1.7;    // triangles with all three sides in (angle_min, cutoff)
};

// Bonds (cell-list neighbour search, minimum image) and, if asked for, angle springs. Throws
// qrl::InvalidInput if a box side is smaller than 2·cutoff. `interrupt` is polled every 4096
// particles (or triangles) of each pass (qrl::Interrupted).
Network connect_springs(const Eigen::Vector3d& box, const std::vector<Eigen::Vector3d>& positions,
                        const SpringRules& rules, const InterruptCheck& interrupt = {});

SpringRules spring_rules(const QrlParameters& parameters);

// quasi_random_sites + connect_springs, both polling `interrupt`.
Network make_quasi_random_network(const QrlParameters& parameters, int realization,
                                  const InterruptCheck& interrupt = {});

}  // namespace qrl
