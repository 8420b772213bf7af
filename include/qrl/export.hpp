#pragma once
// Exporters: a network as a file for the tools of the field (LAMMPS, OVITO/ASE, ParaView). Each
// writer validates the network first (qrl::validate) and throws qrl::InvalidInput if it fails;
// each writes to a stream (open it in binary or text mode alike: the output is plain ASCII, \n
// line ends) and leaves error checking of that stream to the caller. Every number is written with
// round-trip precision (%.17g), particles, bonds and angles in the network's order.
#include <iosfwd>

#include "qrl/network.hpp"

namespace qrl {

// ---- LAMMPS data file (read_data) --------------------------------------------------------------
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
struct LammpsExportCounts {
  long bond_types = 0;   // distinct (r0, k) pairs
  long angle_types = 0;  // distinct (theta0, kphi) pairs
};

// `mass` is the mass of the one atom type (LJ mass units; only dynamics in LAMMPS sees it). Throws
// qrl::InvalidInput if the network fails qrl::validate or mass is not positive and finite.
LammpsExportCounts write_lammps_data(std::ostream& out, const Network& network, double mass = 1.0);

// ---- Legacy VTK (ParaView, VisIt, OVITO) -------------------------------------------------------
// A network as a legacy VTK file (ASCII POLYDATA; ParaView, VisIt, OVITO):
//   POINTS  the N particles (point i = particle i), then one extra point per bond that crosses
//           the periodic boundary: the periodic image of its second particle j, at
//           x_i + minimum_image(x_j − x_i) (outside the box).
//   LINES   one line per bond, in the network's order: i → j, or i → j's image point for a bond
//           that crosses the boundary. So every line has the bond's current length, and nothing is
//           skipped; the image points stick out of the box by less than one bond length.
//   POINT_DATA  `particle` (the particle index, that of j for an image point) and `image`
//               (0 for a particle, 1 for an image point: threshold it away to see only particles)
//               and `coordination` (bonds per particle, of j for an image point).
//   CELL_DATA   `rest_length` and `stiffness` of each bond.
// Coordinates as in the network (not wrapped), with round-trip precision (%.17g).
struct VtkExportCounts {
  int points = 0;        // particles + image points
  int image_points = 0;  // bonds that cross the boundary
};

// Throws qrl::InvalidInput if the network fails qrl::validate.
VtkExportCounts write_vtk(std::ostream& out, const Network& network);

// ---- Extended XYZ (OVITO, ASE) ----------------------------------------------------------------
// A network's particles as extended XYZ (read by OVITO, ASE, ...):
//   N
//   Lattice="Lx 0 0 0 Ly 0 0 0 Lz" Origin="0 0 0" Properties=species:S:1:pos:R:3:coordination:I:1 pbc="T T T"
//   X x y z coordination          (N lines, particles in the network's order)
// Species is "X" for every particle (an unnamed type; ASE reads it as atomic number 0);
// coordination is the particle's number of bonds (linear springs), written when asked for.
// Positions with round-trip precision (%.17g). Bonds themselves are not part of the format:
// OVITO recreates them with its "Create bonds" modifier (cutoff a_cut), or use the VTK export.
// Throws qrl::InvalidInput if the network fails qrl::validate.
void write_extended_xyz(std::ostream& out, const Network& network, bool coordination = true);

}  // namespace qrl
