#pragma once
// A network as a LAMMPS data file (read_data), for running it in LAMMPS with
//   units lj / atom_style angle (atom_style bond when there are no angle springs)
//   bond_style harmonic / angle_style harmonic
// Conventions of the file:
//   - One atom type (type 1, mass `mass`); molecule ID 1 for every atom; atom IDs are the network's
//     0-based particle indices + 1. Positions as in the network, inside the box [0, L) of
//     `0 Lx xlo xhi` etc.; no image flags (all 0): every bond and angle arm is the minimum image,
//     which LAMMPS finds itself in a periodic box since every bond is shorter than half of it.
//   - One bond type per distinct (r0, k) and one angle type per distinct (theta0, kphi), numbered in
//     order of first appearance (in a quasi-random lattice nearly every spring is its own type).
//   - Bond Coeffs `type K r0` with K = k/2, since LAMMPS's harmonic bond is E = K(r − r0)² where
//     qrl's is ½k(r − r0)². Angle Coeffs `type K theta0` with K = kphi/2 (energy per rad²) and
//     theta0 in degrees, chosen so that LAMMPS's conversion theta0/180·π gives back the network's
//     rest angle bit for bit wherever a double allows (for about 3 angles in 4; the others come
//     back within 1 ulp, the closest any double gives).
//   - Angles list `id type arm1 vertex arm2`: LAMMPS's vertex is the middle atom.
//   - Every number is written with round-trip precision (%.17g), bonds and angles in the
//     network's order.
#include <iosfwd>

#include "qrl/network.hpp"

namespace qrl::internal {

struct LammpsExportCounts {
  long bond_types = 0;
  long angle_types = 0;
};

// Throws qrl::InvalidInput if the network fails qrl::validate or mass is not positive and finite.
LammpsExportCounts write_lammps_data(std::ostream& out, const Network& network, double mass = 1.0);

// The value written for a rest angle theta0 (radians): the double d within 4 ulp of theta0·180/π
// whose LAMMPS conversion d/180·π is closest to theta0 (equal to it where possible).
double lammps_degrees(double theta0_radians);

}  // namespace qrl::internal
