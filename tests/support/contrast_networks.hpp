#pragma once
// Networks with stiffness contrast, as a homogenization user feeds qrl, and the comparison of the
// fracture routes event by event on them (tests/stiffness/fracture_certificate_test.cpp and the
// slow tests/slow/fracture_contrast_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "qrl/error.hpp"

#include "qrl/fracture.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network.hpp"
#include "support/lattices.hpp"

namespace qrl::test {

// The network with the stiffness of every `every`-th bond multiplied by `factor`.
inline Network with_stiff_bonds(const Network& network, double factor, int every) {
  Network out(network.box());
  for (const auto& x : network.positions()) out.add_particle(x);
  for (size_t b = 0; b < network.bonds().size(); ++b) {
    const auto& bond = network.bonds()[b];
    out.add_bond(bond.i, bond.j, bond.rest_length, bond.stiffness * (b % static_cast<size_t>(every) == 0 ? factor : 1.0));
  }
  return out;
}

// The network with the bonds inside a sphere of radius `radius` about the box's centre (both
// ends inside) stiffer by `factor`: a stiff inclusion.
inline Network with_stiff_inclusion(const Network& network, double factor, double radius) {
  const Eigen::Vector3d centre = 0.5 * network.box();
  auto inside = [&](int p) { return network.minimum_image(network.positions()[static_cast<size_t>(p)] - centre).norm() < radius; };
  Network out(network.box());
  for (const auto& x : network.positions()) out.add_particle(x);
  for (const auto& bond : network.bonds())
    out.add_bond(bond.i, bond.j, bond.rest_length, bond.stiffness * (inside(bond.i) && inside(bond.j) ? factor : 1.0));
  return out;
}

inline FractureResult broken(const Network& network, FractureRoute route, long max_breaks = 1000000) {
  FractureOptions options;
  options.direction = Eigen::Vector3d(1, 0.3, 0.2);
  options.route = route;
  options.max_breaks = max_breaks;
  return quasi_static_fracture(network, options);
}

// Both routes, event by event: the same bond, loads apart by no more than the sum of the two
// routes' error estimates (each is a bound on its own route's error), every estimate within
// load_tolerance, no rattlers in a bond-only network.
inline void expect_same_events(const FractureResult& update, const FractureResult& reference) {
  ASSERT_EQ(update.events.size(), reference.events.size());
  const double tolerance = FractureOptions{}.load_tolerance;
  for (size_t k = 0; k < update.events.size(); ++k) {
    const auto &u = update.events[k], &r = reference.events[k];
    ASSERT_EQ(u.bond, r.bond) << "event " << k;
    EXPECT_LE(std::abs(u.load - r.load), (u.load_error + r.load_error) * std::abs(r.load)) << "event " << k;
    EXPECT_LE(u.load_error, tolerance) << "event " << k;
    EXPECT_LE(r.load_error, tolerance) << "event " << k;
    EXPECT_GT(u.gap, 0) << "event " << k;
  }
  EXPECT_EQ(update.rattlers, 0);
  EXPECT_EQ(reference.rattlers, 0);
  EXPECT_EQ(update.stop_reason, reference.stop_reason);
  EXPECT_LE(update.max_load_error, tolerance);
}

// Both routes on the N = 3 QRL (k_dev 0.67) with every 10th bond ×1e4 and ×1e6, up to max_breaks
// events, compared by expect_same_events; the update route's results, ×1e4 first.
inline std::vector<FractureResult> stiff_bond_runs(long max_breaks) {
  const Network plain = make_quasi_random_network(lattice(3, 0.67), 0);
  std::vector<FractureResult> out;
  for (const double factor : {1e4, 1e6}) {
    SCOPED_TRACE("factor " + std::to_string(factor));
    const Network network = with_stiff_bonds(plain, factor, 10);
    out.push_back(broken(network, FractureRoute::update, max_breaks));
    expect_same_events(out.back(), broken(network, FractureRoute::refactorize, max_breaks));
  }
  return out;
}

// The message of the SolverFailure (exit code 4's error) that stops the run, or "no refusal".
inline std::string refusal(const Network& network, FractureRoute route, double load_tolerance) {
  FractureOptions options;
  options.direction = Eigen::Vector3d(1, 0.3, 0.2);
  options.route = route;
  options.load_tolerance = load_tolerance;
  try {
    quasi_static_fracture(network, options);
  } catch (const SolverFailure& e) {
    return e.what();
  }
  return "no refusal";
}

}  // namespace qrl::test
