#pragma once
// The whole public API of qrl in one include. Each header also stands alone. "conventions §n" in
// the headers is a section of docs/conventions.md (units, geometry, springs, C, file formats).
//   lattice        quasi-random lattice parameters and the generator (lattice_parameters: the
//                  parameters and sites alone)
//   network        a periodic spring network as plain data; network_io: the qrl-network v1 format
//   stiffness      the static stiffness C with its error estimate (ordering: CHOLMOD's ordering)
//   cross_checks   the dynamic and nonlinear (Ceres) routes to C
//   memory         what a computation will need in memory, asked before it runs
//   elasticity     moduli of a 6×6 C (Voigt, Reuss, Hill, cubic constants, anisotropy)
//   export         the network as a LAMMPS data file, extended XYZ, legacy VTK
//   ensemble       many realizations in parallel; sweep and calibration: studies over parameters
//   error          the exceptions qrl throws
//   version        this qrl's version
#include "qrl/calibration.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/elasticity.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"
#include "qrl/export.hpp"
#include "qrl/fracture.hpp"
#include "qrl/lattice.hpp"
#include "qrl/memory.hpp"
#include "qrl/network.hpp"
#include "qrl/network_io.hpp"
#include "qrl/stiffness.hpp"
#include "qrl/sweep.hpp"
#include "qrl/version.hpp"
