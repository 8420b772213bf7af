#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "qrl/error.hpp"
#include "qrl/lattice_parameters.hpp"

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
  auto check = [](double value, const RealRange& range, const char* name, const std::string& unit) {
    require(range.contains(value), std::string(name) + " = " + value_text(value) + " is out of range: allowed is " +
                                       range.text + unit);
  };
  check(p.kdev, allowed::kdev, "kdev", "");
  check(p.d, allowed::d, "d", "");
  check(p.a_cut, allowed::a_cut, "acut", " (finite, in units of d)");
  check(p.c_L, allowed::c_L, "cL", "");
  check(p.c_phi0, allowed::c_phi0, "cphi0", " (units of c_L*d^2)");
  require(allowed::L_min.contains(p.L_min) && p.L_min <= p.a_cut,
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
