// qrl::validate(const Network&): the checks every solver relies on, reported as the first problem
// found (box, then particles, bonds, angles in order, then duplicates) with what is allowed.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "network/network_source.hpp"
#include "qrl/error.hpp"
#include "qrl/network.hpp"

namespace qrl {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Angles this close to 0 or π have a singular gradient (dθ/dx ∝ 1/sin θ).
constexpr double kAngleMargin = 1e-6;

// False also for NaN.
bool is_regular_angle(double theta) { return theta > kAngleMargin && theta < kPi - kAngleMargin; }

// Shortest text that reads back to the same double, independent of the locale.
std::string number(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

// Names the offending item, e.g. "bond 17"; built only when a check fails.
struct Where {
  const char* kind;
  std::size_t index;
};

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw InvalidInput(where + ": " + what);
}

// Says which item it is, so that a reader can name the item's file line.
[[noreturn]] void fail(Where where, const std::string& what) {
  throw internal::NetworkItemError(
      where.kind, where.index, std::string(where.kind) + " " + std::to_string(where.index) + ": " + what);
}

class Validator {
 public:
  explicit Validator(const Network& network)
      : network_(network),
        particles_(network.particle_count()),
        half_box_(0.5 * network.box().minCoeff()) {}

  void run() const {
    check_box();
    check_positions();
    const auto& bonds = network_.bonds();
    for (std::size_t b = 0; b < bonds.size(); ++b) check_bond(bonds[b], {"bond", b});
    const auto& angles = network_.angles();
    for (std::size_t a = 0; a < angles.size(); ++a) check_angle(angles[a], {"angle", a});
    check_duplicate_bonds();
    check_duplicate_angles();
  }

 private:
  void check_box() const {
    static const char* const names[] = {"Lx", "Ly", "Lz"};
    for (int c = 0; c < 3; ++c) {
      const double side = network_.box()[c];
      if (!std::isfinite(side) || side <= 0.0) {
        fail("box", std::string("side ") + names[c] + " = " + number(side) +
                        ": allowed is a finite side > 0");
      }
    }
  }

  void check_positions() const {
    const auto& positions = network_.positions();
    for (std::size_t p = 0; p < positions.size(); ++p) {
      if (!positions[p].allFinite()) {
        const Eigen::Vector3d& x = positions[p];
        fail(Where{"particle", p}, "position (" + number(x.x()) + ", " + number(x.y()) + ", " +
                                       number(x.z()) +
                                       ") is not finite: allowed are finite coordinates");
      }
    }
  }

  void check_index(int index, const char* name, Where where) const {
    if (index < 0 || index >= particles_) {
      fail(where, std::string("index ") + name + " = " + std::to_string(index) +
                      " is out of range: allowed is 0 <= " + name + " < " +
                      std::to_string(particles_) + " (particles)");
    }
  }

  // Lengths of half the smallest box side or more have no unique minimum image.
  void check_within_half_box(double length, const char* what, Where where) const {
    if (!(length < half_box_)) {
      fail(where, std::string(what) + " = " + number(length) +
                      " is not below half the smallest box side (" + number(half_box_) +
                      "), so its minimum image is not unique: the box must be larger than twice "
                      "the longest bond or angle arm");
    }
  }

  Eigen::Vector3d separation(int from, int to) const {
    return network_.minimum_image(network_.positions()[to] - network_.positions()[from]);
  }

  void check_bond(const Bond& bond, Where where) const {
    check_index(bond.i, "i", where);
    check_index(bond.j, "j", where);
    if (bond.i == bond.j) {
      fail(where, "i = j = " + std::to_string(bond.i) +
                      ": allowed is a bond between two different particles");
    }
    if (!std::isfinite(bond.rest_length) || bond.rest_length <= 0.0) {
      fail(where, "rest length r0 = " + number(bond.rest_length) + ": allowed is a finite r0 > 0");
    }
    if (!std::isfinite(bond.stiffness)) {
      fail(where, "stiffness k = " + number(bond.stiffness) + ": allowed is a finite k");
    }
    check_within_half_box(bond.rest_length, "rest length r0", where);
    // stableNorm: a plain norm squares first and overflows (underflows) for lengths beyond 1e±154.
    const double length = separation(bond.i, bond.j).stableNorm();
    check_within_half_box(length, "current length", where);
    if (length == 0.0) {
      fail(where, "particles " + std::to_string(bond.i) + " and " + std::to_string(bond.j) +
                      " are at the same position, so the bond has no direction: allowed is a "
                      "current length > 0");
    }
  }

  void check_angle(const AngleSpring& angle, Where where) const {
    check_index(angle.vertex, "vertex", where);
    check_index(angle.arm1, "arm1", where);
    check_index(angle.arm2, "arm2", where);
    // Arms are minimum images, so one particle gives one arm vector: arm1 = arm2 is always a
    // zero angle.
    if (angle.vertex == angle.arm1 || angle.vertex == angle.arm2 || angle.arm1 == angle.arm2) {
      fail(where, "vertex " + std::to_string(angle.vertex) + ", arms " +
                      std::to_string(angle.arm1) + " and " + std::to_string(angle.arm2) +
                      " repeat a particle: allowed are three different particles");
    }
    if (!is_regular_angle(angle.rest_angle)) {
      fail(where, "rest angle theta0 = " + number(angle.rest_angle) +
                      " rad: allowed is 1e-6 < theta0 < pi - 1e-6 (the gradient is singular at "
                      "0 and pi)");
    }
    if (!std::isfinite(angle.stiffness)) {
      fail(where, "stiffness kphi = " + number(angle.stiffness) + ": allowed is a finite kphi");
    }
    const Eigen::Vector3d arm1 = separation(angle.vertex, angle.arm1);
    const Eigen::Vector3d arm2 = separation(angle.vertex, angle.arm2);
    const double length1 = arm1.stableNorm(), length2 = arm2.stableNorm();
    check_within_half_box(length1, "length of arm 1", where);
    check_within_half_box(length2, "length of arm 2", where);
    if (length1 == 0.0 || length2 == 0.0) {
      fail(where,
           "an arm particle is at the position of the vertex, so the angle is undefined: "
           "allowed are arms of length > 0");
    }
    const Eigen::Vector3d unit1 = arm1 / length1, unit2 = arm2 / length2;  // scale-free
    const double current = std::atan2(unit1.cross(unit2).norm(), unit1.dot(unit2));
    if (!is_regular_angle(current)) {
      fail(where, "current angle " + number(current) +
                      " rad: allowed is 1e-6 < angle < pi - 1e-6 (the gradient is singular at 0 "
                      "and pi)");
    }
  }

  // A key per spring and its index; after sorting, equal neighbouring keys are duplicates.
  struct Keyed {
    std::uint64_t key_high;
    std::uint64_t key_low;
    std::size_t index;
    bool operator<(const Keyed& other) const {
      if (key_high != other.key_high) return key_high < other.key_high;
      if (key_low != other.key_low) return key_low < other.key_low;
      return index < other.index;
    }
  };

  // The first repeat in input order: the smallest index whose key occurred before it.
  // Returns {repeat, original}, or {npos, npos} when there is none. O(M log M).
  static std::pair<std::size_t, std::size_t> first_repeat(std::vector<Keyed> keyed) {
    constexpr std::size_t none = static_cast<std::size_t>(-1);
    std::sort(keyed.begin(), keyed.end());
    std::pair<std::size_t, std::size_t> found{none, none};
    for (std::size_t n = 1; n < keyed.size(); ++n) {
      const Keyed& previous = keyed[n - 1];
      const Keyed& current = keyed[n];
      const bool same =
          previous.key_high == current.key_high && previous.key_low == current.key_low;
      if (same && current.index < found.first) found = {current.index, previous.index};
    }
    return found;
  }

  void check_duplicate_bonds() const {
    const auto& bonds = network_.bonds();
    std::vector<Keyed> keyed;
    keyed.reserve(bonds.size());
    for (std::size_t b = 0; b < bonds.size(); ++b) {
      const auto [low, high] = std::minmax(bonds[b].i, bonds[b].j);
      keyed.push_back({static_cast<std::uint64_t>(low), static_cast<std::uint64_t>(high), b});
    }
    const auto [repeat, original] = first_repeat(std::move(keyed));
    if (repeat == static_cast<std::size_t>(-1)) return;
    const auto [low, high] = std::minmax(bonds[repeat].i, bonds[repeat].j);
    fail(Where{"bond", repeat}, "joins particles " + std::to_string(low) + " and " +
                                    std::to_string(high) + " like bond " +
                                    std::to_string(original) + ": allowed is one bond per pair");
  }

  void check_duplicate_angles() const {
    const auto& angles = network_.angles();
    std::vector<Keyed> keyed;
    keyed.reserve(angles.size());
    for (std::size_t a = 0; a < angles.size(); ++a) {
      const auto [low, high] = std::minmax(angles[a].arm1, angles[a].arm2);
      const std::uint64_t arms =
          (static_cast<std::uint64_t>(low) << 32) | static_cast<std::uint64_t>(high);
      keyed.push_back({static_cast<std::uint64_t>(angles[a].vertex), arms, a});
    }
    const auto [repeat, original] = first_repeat(std::move(keyed));
    if (repeat == static_cast<std::size_t>(-1)) return;
    const AngleSpring& angle = angles[repeat];
    fail(Where{"angle", repeat}, "at vertex " + std::to_string(angle.vertex) + " between arms " +
                                     std::to_string(angle.arm1) + " and " +
                                     std::to_string(angle.arm2) + " repeats angle " +
                                     std::to_string(original) +
                                     ": allowed is one angle spring per vertex and pair of arms");
  }

  const Network& network_;
  int particles_;
  double half_box_;
};

}  // namespace

void validate(const Network& network) { Validator(network).run(); }

}  // namespace qrl
