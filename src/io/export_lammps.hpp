#pragma once
// A network as a LAMMPS data file (read_data), for running it in LAMMPS with
//   units lj / atom_style angle (atom_style bond when there are no angle springs)
//   bond_style harmonic / angle_style harmonic
// Conventions of the file:
//   - One atom type (type 1, mass `mass`); molecule ID 1 for every atom; atom IDs are the network's
//     0-based particle indices + 1. Positions wrapped into the box [0, L) of `0 Lx xlo xhi` etc.
//     (unchanged where already inside); no image flags (all 0): every bond and angle arm is the
//     minimum image, which LAMMPS finds itself (closest image) since every bond and arm is shorter
//     than half the box. LAMMPS then warns "Inconsistent image flags" (a periodic network has
//     bonds across the boundary) and, in boxes below 4.4 × the longest bond (N ≤ 5 cells at
//     a_cut = 1.9 d), "Bond/angle/dihedral extent > half of periodic box length" (its estimate is
//     2.2 × the longest bond; an angle's real extent is < a_cut by the triangle rule). Both are
//     harmless here: tools/lammps_check.py reproduces qrl's C through this file to ~1e-10.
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
// LAMMPS reads it with (styles before read_data: the file has Coeffs sections)
//   units lj / atom_style angle / boundary p p p / bond_style harmonic / angle_style harmonic
//   read_data FILE / pair_style zero 2.0 / pair_coeff * * / special_bonds lj/coul 1 1 1
//   comm_modify cutoff 4.5      (ghost atoms must cover the longest bond and angle arm)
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
