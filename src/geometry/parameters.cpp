#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "qrl/error.hpp"
#include "qrl/lattice_parameters.hpp"

namespace {

constexpr double kMinScale = 1e-50, kMaxScale = 1e50, kMaxAngular = 1e8;

}  // namespace

namespace qrl {

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidInput(message);
}

std::string value_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

bool QrlParameters::is_valid(std::string* why) const {
  try {
    validate(*this);
  } catch (const InvalidInput& e) {
    if (why != nullptr) *why = e.what();
    return false;
  }
  return true;
}

void validate(const QrlParameters& p) {
  require(p.cells >= 1, "cells = " + std::to_string(p.cells) + " is out of range: allowed is an integer >= 1 with box side N*sqrt(2)*d >= 2*a_cut");
  require(std::isfinite(p.kdev) && p.kdev >= 0.0 && p.kdev < 1.0,
          "kdev = " + value_text(p.kdev) + " is out of range: allowed is 0 <= kdev < 1");
  // Scales: the generator squares and cubes lengths (cell lists, volumes) and the lattice's moduli
  // are c_L/d, so the ranges keep every such intermediate far inside double precision.
  require(std::isfinite(p.d) && p.d >= kMinScale && p.d <= kMaxScale,
          "d = " + value_text(p.d) + " is out of range: allowed is 1e-50 <= d <= 1e50");
  require(std::isfinite(p.a_cut) && p.a_cut > 0.0,
          "acut = " + value_text(p.a_cut) + " is out of range: allowed is a finite a_cut > 0 (in units of d)");
  require(std::isfinite(p.c_L) && p.c_L >= kMinScale && p.c_L <= kMaxScale,
          "cL = " + value_text(p.c_L) + " is out of range: allowed is 1e-50 <= cL <= 1e50");
  require(std::isfinite(p.c_phi0) && std::abs(p.c_phi0) <= kMaxAngular,
          "cphi0 = " + value_text(p.c_phi0) + " is out of range: allowed is -1e8 <= cphi0 <= 1e8 (units of c_L*d^2)");
  require(std::isfinite(p.L_min) && p.L_min >= 0.0 && p.L_min <= p.a_cut,
          "lmin = " + value_text(p.L_min) + " is out of range: allowed is 0 <= L_min <= a_cut = " +
              value_text(p.a_cut) + " (in units of d)");
  const double side = p.cells * std::sqrt(2.0);  // in units of d
  require(side >= 2.0 * p.a_cut,
          "cells = " + std::to_string(p.cells) + " is out of range: the box side N*sqrt(2)*d = " +
              value_text(side) + " d must be >= 2*a_cut = " + value_text(2.0 * p.a_cut) +
              " d so that the minimum image is unique");
}

double default_lmin(double smallest_acut, bool angle_springs) {
  const double lmin = QrlParameters{}.L_min;
  return angle_springs ? lmin : std::min(lmin, smallest_acut);
}

bool has_angle_springs(const QrlParameters& p) { return p.c_phi0 != 0.0 && p.L_min < p.a_cut; }

Eigen::Vector3d lattice_box(const QrlParameters& p) {
  return Eigen::Vector3d::Constant(p.cells * std::sqrt(2.0) * p.d);
}

}  // namespace qrl
