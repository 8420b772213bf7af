#pragma once
// Small random periodic networks built by hand for the mechanics tests, independent of the
// lattice generator: particles uniform in a box (kept apart so no bond is tiny), a bond for every
// pair closer than a cutoff (minimum image), angle springs at random vertices between two of its
// bonded neighbours. Rest values are deliberately off the current ones (the state is not at
// rest); at_rest() resets them. Also matrix comparison helpers shared by the tests.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include "mechanics/spring_terms.hpp"
#include "qrl/network.hpp"

namespace qrl::test {

// Uniform doubles from the raw 64-bit engine output, as conventions §2 asks, so the test networks are
// the same on every standard library.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : engine_(seed) {}
  double operator()(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }
  int index(int n) { return static_cast<int>(engine_() % static_cast<std::uint64_t>(n)); }

 private:
  std::mt19937_64 engine_;
};

struct RandomNetworkOptions {
  int particles = 24;
  // Each side > 2·1.2·cutoff, twice the longest bond or rest length: unique minimum images, and
  // validate() accepts the network.
  Eigen::Vector3d box{4.9, 5.5, 5.2};
  double cutoff = 2.0;
  double min_separation = 0.6;
  // Particles lie in the central fraction of each side (1 = the whole box); with a small enough
  // fraction no bond crosses the boundary.
  double region_fraction = 1.0;
  int angles = 30;
  // Angle springs only where sin θ > this: the finite-difference tests need θ well inside (0, π).
  double min_sin_angle = 0.2;
  std::uint64_t seed = 1;
};

inline Network random_network(const RandomNetworkOptions& opt) {
  Uniform uniform(opt.seed);
  Network net(opt.box);
  while (net.particle_count() < opt.particles) {
    Eigen::Vector3d x;
    for (int c = 0; c < 3; ++c)
      x[c] = opt.box[c] * uniform(0.5 - 0.5 * opt.region_fraction, 0.5 + 0.5 * opt.region_fraction);
    const bool clear = std::all_of(
        net.positions().begin(), net.positions().end(),
        [&](const auto& y) { return net.minimum_image(x - y).norm() >= opt.min_separation; });
    if (clear) net.add_particle(x);
  }
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(opt.particles));
  for (int i = 0; i < opt.particles; ++i)
    for (int j = i + 1; j < opt.particles; ++j) {
      const double r = net.minimum_image(net.positions()[j] - net.positions()[i]).norm();
      if (r >= opt.cutoff) continue;
      net.add_bond(i, j, r * uniform(0.8, 1.2), uniform(0.5, 2.0));
      neighbours[static_cast<std::size_t>(i)].push_back(j);
      neighbours[static_cast<std::size_t>(j)].push_back(i);
    }
  std::set<std::array<int, 3>> chosen;
  int tries = 0;
  while (static_cast<int>(net.angles().size()) < opt.angles && ++tries < 100 * opt.angles) {
    const int v = uniform.index(opt.particles);
    const auto& nb = neighbours[static_cast<std::size_t>(v)];
    if (nb.size() < 2) continue;
    const int j = nb[static_cast<std::size_t>(uniform.index(static_cast<int>(nb.size())))];
    const int k = nb[static_cast<std::size_t>(uniform.index(static_cast<int>(nb.size())))];
    // Distinct springs only (validate() refuses duplicates).
    if (j == k || !chosen.insert({v, std::min(j, k), std::max(j, k)}).second) continue;
    const Eigen::Vector3d a = net.minimum_image(net.positions()[j] - net.positions()[v]);
    const Eigen::Vector3d b = net.minimum_image(net.positions()[k] - net.positions()[v]);
    const double theta = internal::angle(a, b);
    if (std::sin(theta) < opt.min_sin_angle) continue;
    // Stiffnesses of both signs (conventions §1 allows c_φ0 < 0).
    net.add_angle(v, j, k, std::clamp(theta + uniform(-0.3, 0.3), 0.05, 3.09), uniform(-1.0, 1.0));
  }
  return net;
}

// The same network with every rest value set to its current value: a stress-free reference.
inline Network at_rest(const Network& net) {
  Network out(net.box());
  for (const auto& x : net.positions()) out.add_particle(x);
  const auto& x = net.positions();
  for (const Bond& b : net.bonds())
    out.add_bond(b.i, b.j, net.minimum_image(x[b.j] - x[b.i]).norm(), b.stiffness);
  for (const AngleSpring& s : net.angles())
    out.add_angle(s.vertex, s.arm1, s.arm2,
                  internal::angle(net.minimum_image(x[s.arm1] - x[s.vertex]),
                                  net.minimum_image(x[s.arm2] - x[s.vertex])),
                  s.stiffness);
  return out;
}

// Every particle moved by t and wrapped back into [0, L): physically the same network, but each
// bond may now cross the box boundary where it did not, or the other way round.
inline Network translated(const Network& net, const Eigen::Vector3d& t) {
  Network out(net.box());
  for (const auto& x : net.positions()) {
    Eigen::Vector3d y = x + t;
    for (int c = 0; c < 3; ++c) y[c] -= net.box()[c] * std::floor(y[c] / net.box()[c]);
    out.add_particle(y);
  }
  for (const Bond& b : net.bonds()) out.add_bond(b.i, b.j, b.rest_length, b.stiffness);
  for (const AngleSpring& s : net.angles())
    out.add_angle(s.vertex, s.arm1, s.arm2, s.rest_angle, s.stiffness);
  return out;
}

// max|actual − expected| ≤ tolerance·max|expected|: errors measured against the scale of the
// whole quantity, since individual entries may be (near) zero.
template <class A, class B>
::testing::AssertionResult close_relative(const Eigen::MatrixBase<A>& actual,
                                          const Eigen::MatrixBase<B>& expected, double tolerance) {
  const double scale = expected.cwiseAbs().maxCoeff();
  const double error = (actual - expected).cwiseAbs().maxCoeff();
  if (error <= tolerance * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "max error " << error << " > " << tolerance << " x scale " << scale;
}

}  // namespace qrl::test
