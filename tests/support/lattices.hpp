#pragma once
// The lattices and cases the tests share: one place for the paper's defaults, instead of a copy of
// lattice() in every test file.
#include <ostream>

#include "qrl/cross_checks.hpp"
#include "qrl/lattice.hpp"

namespace qrl::test {

// A quasi-random lattice of `cells` FCC cells per side (the paper's k_dev 0.67 and L_min 1.7 d
// unless given; c_phi0 in c_L·d², 0: bonds only; d the nearest-neighbour distance).
inline QrlParameters lattice(int cells, double kdev = 0.67, double cphi0 = 0.0, double lmin = 1.7,
                             double d = 1.0) {
  QrlParameters p;
  p.cells = cells;
  p.kdev = kdev;
  p.c_phi0 = cphi0;
  p.L_min = lmin;
  p.d = d;
  return p;
}

// The paper's dynamic-relaxation scales for a generated lattice: c_L, and d_min/d = 1 − k_dev.
inline DynamicOptions paper_dynamic_options(const QrlParameters& p) {
  DynamicOptions o;
  o.bond_stiffness = p.c_L;
  o.dmin_over_d = 1 - p.kdev;
  return o;
}

// A parameterised case of lattice size and angle stiffness, printed by name in test listings
// (gtest would print the struct's bytes).
struct SizeCase {
  const char* name;
  int cells;
  double cphi0;
};

inline void PrintTo(const SizeCase& c, std::ostream* os) {
  *os << c.name << " (N = " << c.cells << ", c_phi0 = " << c.cphi0 << ")";
}

}  // namespace qrl::test
