#pragma once
// The parameters of a quasi-random lattice and its sites (Tsaplin & Kuzkin 2018; conventions §2):
// FCC sites randomly displaced towards their octahedral holes. The geometry layer's part of
// qrl/lattice.hpp, which adds the springs that join the sites into a network.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "qrl/error.hpp"  // InterruptCheck

namespace qrl {

// The parameters of the model, in the units of conventions §1. Defaults are the paper's.
struct QrlParameters {
  int cells = 20;          // N: FCC cubic cells per box side (box side N·√2·d); box ≥ 2·a_cut
  double kdev = 0.67;      // displacement amplitude k_dev = 1 − d_min/d, 0 ≤ k_dev < 1
  double d = 1.0;          // nearest-neighbour distance of the perfect FCC, > 0 (length unit)
  double a_cut = 1.9;      // bond cutoff, in units of d, > 0 (pairs strictly closer are bonded)
  double c_L = 1.0;        // bond stiffness scale, > 0; bond stiffness c_ij = c_L·d/d_ij
  double c_phi0 = 0.0;     // angular stiffness in units of c_L·d², any finite real; 0 = no angles
  double L_min = 1.7;      // angle-shell lower bound in units of d, 0 ≤ L_min ≤ a_cut
  std::uint64_t seed = 1;  // realization r draws from a stream derived from (seed, r)

  // False, with the first parameter outside its allowed range, its value and the range in *why
  // (when given); validate() throws that message as qrl::InvalidInput.
  bool is_valid(std::string* why = nullptr) const;
};

// The allowed range of a real parameter: finite, and lower ≤ (or <) value ≤ (or <) upper. One
// table for validate() and for the tools' options and --help, so a range is written once.
struct RealRange {
  double lower, upper;
  bool lower_included, upper_included;
  const char* text;  // as messages and --help state it, e.g. "0 <= kdev < 1"
  constexpr bool contains(double v) const {
    return v - v == 0 && (lower_included ? v >= lower : v > lower) && (upper_included ? v <= upper : v < upper);
  }
};

// The ranges of QrlParameters' real fields. The scales (d, c_L) keep every intermediate of the
// generator (squared and cubed lengths, moduli in c_L/d) far inside double precision. L_min must
// also be ≤ a_cut, which validate() checks besides.
namespace allowed {
inline constexpr double kHuge = 1.7976931348623157e308;
inline constexpr RealRange kdev{0, 1, true, false, "0 <= kdev < 1"};
inline constexpr RealRange d{1e-50, 1e50, true, true, "1e-50 <= d <= 1e50"};
inline constexpr RealRange a_cut{0, kHuge, false, true, "acut > 0"};
inline constexpr RealRange c_L{1e-50, 1e50, true, true, "1e-50 <= cL <= 1e50"};
inline constexpr RealRange c_phi0{-1e8, 1e8, true, true, "-1e8 <= cphi0 <= 1e8"};
inline constexpr RealRange L_min{0, kHuge, true, true, "0 <= lmin <= acut"};
}  // namespace allowed

// Throws qrl::InvalidInput naming the first parameter outside its allowed range.
void validate(const QrlParameters& parameters);

// The L_min of a lattice whose caller gave none (the tools' --lmin, Python's lmin): the default of
// QrlParameters, except that without angle springs, where L_min changes nothing, it follows a
// smaller a_cut. smallest_acut: the smallest a_cut of the run (a sweep over a_cut has several);
// angle_springs: whether any of its lattices has c_phi0 ≠ 0. With angle springs a default above
// smallest_acut is returned as it is, for validate (or the caller) to refuse.
double default_lmin(double smallest_acut, bool angle_springs);

// True when the parameters ask for angle springs (c_phi0 ≠ 0 and L_min < a_cut).
bool has_angle_springs(const QrlParameters& parameters);

// Box side lengths (cubic) of the lattice.
Eigen::Vector3d lattice_box(const QrlParameters& parameters);

// The displaced FCC sites of one realization, wrapped into the box [0, L)³. Deterministic in
// (seed, realization) on every compiler and thread count. `interrupt` is polled every 65536 sites.
std::vector<Eigen::Vector3d> quasi_random_sites(const QrlParameters& parameters, int realization,
                                                const InterruptCheck& interrupt = {});

}  // namespace qrl
