#include "mechanics/spring_system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "network/network_source.hpp"

namespace qrl::internal {

namespace {

// The integer image vector s with x_to − x_from + diag(L)·s the minimum image. nearbyint, as in
// Network::minimum_image, so both agree on which image a separation of exactly L/2 takes.
// Throws NetworkItemError naming the spring when a count does not fit ImageShift.
ImageShift image_shift(const Network& network, int from, int to, const char* item, std::size_t index) {
  const Eigen::Vector3d delta = network.positions()[to] - network.positions()[from];
  ImageShift shift;
  for (int c = 0; c < 3; ++c) {
    const double count = -std::nearbyint(delta[c] / network.box()[c]);
    if (!(std::abs(count) <= std::numeric_limits<std::int16_t>::max()))
      throw NetworkItemError(item, index, std::string(item) + " " + std::to_string(index) + ": particles " +
                                              std::to_string(from) + " and " + std::to_string(to) +
                                              " are more than 32767 box lengths apart; wrap the positions into the box");
    shift.count[c] = static_cast<std::int16_t>(count);
  }
  return shift;
}

}  // namespace

SpringSystem make_spring_system(const Network& network) {
  SpringSystem system;
  system.box = network.box();
  system.particles = network.particle_count();
  system.positions = reference_coordinates(network);
  system.bonds.reserve(network.bonds().size());
  for (std::size_t s = 0; s < network.bonds().size(); ++s) {
    const Bond& b = network.bonds()[s];
    system.bonds.push_back({b.i, b.j, image_shift(network, b.i, b.j, "bond", s), b.rest_length, b.stiffness});
  }
  system.angles.reserve(network.angles().size());
  for (std::size_t s = 0; s < network.angles().size(); ++s) {
    const AngleSpring& a = network.angles()[s];
    system.angles.push_back({a.vertex, a.arm1, a.arm2, image_shift(network, a.vertex, a.arm1, "angle", s),
                             image_shift(network, a.vertex, a.arm2, "angle", s), a.rest_angle, a.stiffness});
  }
  return system;
}

double power_of_two(double x) {
  if (!(std::isfinite(x) && x != 0.0)) return 1.0;
  return std::ldexp(1.0, std::ilogb(x));
}

UnitScale natural_units(const SpringSystem& system) {
  UnitScale unit;
  if (!system.bonds.empty()) {
    // A mean of numbers that may be near the largest double: average their scaled values.
    const double first = power_of_two(system.bonds.front().rest_length);
    double mean = 0.0;
    for (const auto& b : system.bonds) mean += b.rest_length / first;
    unit.length = power_of_two(first * (mean / static_cast<double>(system.bonds.size())));
  } else if (system.particles > 0) {
    unit.length = power_of_two(system.box.minCoeff() / std::cbrt(static_cast<double>(system.particles)));
  }
  double largest = 0.0;
  for (const auto& b : system.bonds) largest = std::max(largest, std::abs(b.stiffness));
  const double inverse_area = 1.0 / (unit.length * unit.length);  // exact: a power of two
  for (const auto& a : system.angles)
    largest = std::max(largest, std::abs(a.stiffness) * inverse_area);
  unit.stiffness = power_of_two(largest);
  return unit;
}

void rescale(SpringSystem& system, const UnitScale& unit) {
  // Powers of two: every division below is exact (barring underflow of subnormal values).
  system.box /= unit.length;
  system.positions /= unit.length;
  for (auto& b : system.bonds) {
    b.rest_length /= unit.length;
    b.stiffness /= unit.stiffness;
  }
  for (auto& a : system.angles) a.stiffness = a.stiffness / unit.stiffness / unit.length / unit.length;
}

Eigen::VectorXd reference_coordinates(const Network& network) {
  Eigen::VectorXd x(3 * network.particle_count());
  for (int p = 0; p < network.particle_count(); ++p) x.segment<3>(3 * p) = network.positions()[p];
  return x;
}

bool has_negative_stiffness(const SpringSystem& system) {
  for (const auto& b : system.bonds)
    if (b.stiffness < 0) return true;
  for (const auto& a : system.angles)
    if (a.stiffness < 0) return true;
  return false;
}

double stiffness_contrast(const SpringSystem& system) {
  std::vector<double> k;
  k.reserve(system.bonds.size() + system.angles.size());
  for (const auto& b : system.bonds) k.push_back(std::abs(b.stiffness));
  for (const auto& a : system.angles) k.push_back(std::abs(a.stiffness));
  if (k.empty()) return 1.0;
  const double largest = *std::max_element(k.begin(), k.end());
  auto middle = k.begin() + static_cast<std::ptrdiff_t>(k.size() / 2);
  std::nth_element(k.begin(), middle, k.end());
  return *middle > 0 ? largest / *middle : std::numeric_limits<double>::infinity();
}

}  // namespace qrl::internal
