// LAMMPS data file writer; the conventions are in qrl/export.hpp.
#include "export/export_lammps.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "export/export_common.hpp"
#include "qrl/error.hpp"
#include "qrl/export.hpp"

namespace qrl::internal {
namespace {

// LAMMPS's MY_PI (math_const.h) and its conversion in angle_style harmonic's coeff():
// theta0 = theta0_one/180.0 * MY_PI.
constexpr double kLammpsPi = 3.14159265358979323846;

double lammps_radians(double degrees) { return degrees / 180.0 * kLammpsPi; }

// Types numbered 1, 2, ... by first appearance of each distinct (value, stiffness) pair.
class TypeTable {
 public:
  int type_of(double value, double stiffness) {
    const auto [it, inserted] =
        index_.emplace(std::make_pair(value, stiffness), static_cast<int>(entries_.size()) + 1);
    if (inserted) entries_.emplace_back(value, stiffness);
    return it->second;
  }
  const std::vector<std::pair<double, double>>& entries() const { return entries_; }

 private:
  std::map<std::pair<double, double>, int> index_;
  std::vector<std::pair<double, double>> entries_;
};

}  // namespace

double lammps_degrees(double theta0_radians) {
  const double estimate = theta0_radians / kLammpsPi * 180.0;
  if (!std::isfinite(estimate)) return estimate;
  // Search a few ulp either side for a value LAMMPS converts back exactly; else keep the one whose
  // conversion is closest (ties: the estimate).
  double best = estimate;
  double best_error = std::abs(lammps_radians(estimate) - theta0_radians);
  double down = estimate, up = estimate;
  for (int step = 0; step < 4 && best_error > 0.0; ++step) {
    down = std::nextafter(down, -std::numeric_limits<double>::infinity());
    up = std::nextafter(up, std::numeric_limits<double>::infinity());
    for (const double candidate : {down, up}) {
      const double error = std::abs(lammps_radians(candidate) - theta0_radians);
      if (error < best_error) {
        best = candidate;
        best_error = error;
      }
    }
  }
  return best;
}

}  // namespace qrl::internal

namespace qrl {

using internal::lammps_degrees;
using internal::TypeTable;
namespace exporting = internal::exporting;

LammpsExportCounts write_lammps_data(std::ostream& out, const Network& network, double mass) {
  validate(network);
  if (!(mass > 0.0) || !std::isfinite(mass))
    throw InvalidInput("LAMMPS export: mass = " + fmt::format("{:.17g}", mass) +
                       ": allowed is a finite mass > 0");

  TypeTable bond_types, angle_types;
  std::vector<int> bond_type, angle_type;
  bond_type.reserve(network.bonds().size());
  angle_type.reserve(network.angles().size());
  for (const Bond& b : network.bonds()) bond_type.push_back(bond_types.type_of(b.rest_length, b.stiffness));
  for (const AngleSpring& a : network.angles())
    angle_type.push_back(angle_types.type_of(a.rest_angle, a.stiffness));
  const bool angles = !network.angles().empty();
  const Eigen::Vector3d& box = network.box();

  exporting::Writer w(out);
  w.print("LAMMPS data file from qrl: {} particles, {} bonds, {} angle springs "
          "(bond_style harmonic, angle_style harmonic, units of the network)\n\n",
          network.particle_count(), network.bonds().size(), network.angles().size());
  w.print("{} atoms\n{} bonds\n", network.particle_count(), network.bonds().size());
  if (angles) w.print("{} angles\n", network.angles().size());
  w.print("1 atom types\n{} bond types\n", bond_types.entries().size());
  if (angles) w.print("{} angle types\n", angle_types.entries().size());
  w.print("\n{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n", 0.0, box.x(),
          0.0, box.y(), 0.0, box.z());
  w.print("\nMasses\n\n1 {:.17g}\n", mass);

  // bond_style harmonic: E = K (r - r0)^2, so K = k/2 (exact in binary floating point).
  w.print("\nBond Coeffs # harmonic\n\n");
  int type = 0;
  for (const auto& [r0, k] : bond_types.entries()) w.print("{} {:.17g} {:.17g}\n", ++type, 0.5 * k, r0);
  if (angles) {
    // angle_style harmonic: E = K (theta - theta0)^2, theta0 in degrees, K per rad^2.
    w.print("\nAngle Coeffs # harmonic\n\n");
    type = 0;
    for (const auto& [theta0, kphi] : angle_types.entries())
      w.print("{} {:.17g} {:.17g}\n", ++type, 0.5 * kphi, lammps_degrees(theta0));
  }

  w.print("\nAtoms # {}\n\n", angles ? "angle" : "bond");
  for (int p = 0; p < network.particle_count(); ++p) {
    const Eigen::Vector3d x = exporting::wrapped(network.positions()[static_cast<std::size_t>(p)], box);
    w.print("{} 1 1 {:.17g} {:.17g} {:.17g}\n", p + 1, x.x(), x.y(), x.z());
  }
  if (!network.bonds().empty()) {
    w.print("\nBonds\n\n");
    for (std::size_t b = 0; b < network.bonds().size(); ++b) {
      const Bond& bond = network.bonds()[b];
      w.print("{} {} {} {}\n", b + 1, bond_type[b], bond.i + 1, bond.j + 1);
    }
  }
  if (angles) {
    w.print("\nAngles\n\n");
    for (std::size_t a = 0; a < network.angles().size(); ++a) {
      const AngleSpring& s = network.angles()[a];
      w.print("{} {} {} {} {}\n", a + 1, angle_type[a], s.arm1 + 1, s.vertex + 1, s.arm2 + 1);
    }
  }
  w.flush();
  return {static_cast<long>(bond_types.entries().size()), static_cast<long>(angle_types.entries().size())};
}

}  // namespace qrl
