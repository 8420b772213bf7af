// The certificate of fracture events on contrast networks to failure (issue 26; the fast
// tests/stiffness/fracture_certificate_test.cpp runs the first few hundred events of the same):
// every 10th bond ×1e4 and ×1e6 to failure (~1 800 events; before the certificate the update route
// broke bond 1814 of the ×1e6 network at a load 0.39 % off, exit 0), ×1e12 refused by both routes at
// the same event (before: 4 "rattlers" pruned from a bond-only network), and plain N = 4 lattices
// with angle springs.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "qrl/fracture.hpp"
#include "qrl/lattice.hpp"
#include "support/contrast_networks.hpp"
#include "support/lattices.hpp"

namespace {

using qrl::test::broken;
using qrl::test::refusal;
using qrl::test::with_stiff_bonds;

TEST(FractureContrast, StiffBondsGiveTheSameEventsToFailure) {
  const auto update = qrl::test::stiff_bond_runs(1000000);  // ×1e4, ×1e6
  for (const auto& run : update) {
    EXPECT_EQ(run.stop_reason, qrl::FractureStop::modulus);
    EXPECT_GT(run.events.size(), 1700u) << "to failure";
  }
  EXPECT_GT(update[1].refreshes, 0) << "the ×1e6 network needs fresh factorisations";
}

TEST(FractureContrast, WhatDoublePrecisionCannotDecideIsRefusedByBothRoutes) {
  const qrl::Network plain = qrl::make_quasi_random_network(qrl::test::lattice(3, 0.67), 0);
  const qrl::Network network = with_stiff_bonds(plain, 1e12, 10);
  const std::string update = refusal(network, qrl::FractureRoute::update, 1e-8);
  const std::string reference = refusal(network, qrl::FractureRoute::refactorize, 1e-8);
  EXPECT_NE(update.find("cannot be certified"), std::string::npos) << update;
  // "fracture, event E": the same event.
  EXPECT_EQ(update.substr(0, update.find(':')), reference.substr(0, reference.find(':'))) << update << "\n" << reference;
}

TEST(FractureContrast, PlainLatticesWithAngleSpringsGiveTheSameEventsByBothRoutes) {
  // N = 4 (256 particles), c_phi0 = 0.5, FCC and QRL, 150 events: rattlers may appear here (angle
  // springs), and both routes prune the same.
  for (const double kdev : {0.0, 0.67}) {
    const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(4, kdev, 0.5), 0);
    const auto update = broken(network, qrl::FractureRoute::update, 150);
    const auto reference = broken(network, qrl::FractureRoute::refactorize, 150);
    ASSERT_EQ(update.events.size(), reference.events.size());
    for (size_t k = 0; k < update.events.size(); ++k) {
      ASSERT_EQ(update.events[k].bond, reference.events[k].bond) << "k_dev " << kdev << ", event " << k;
      EXPECT_LE(std::abs(update.events[k].load - reference.events[k].load),
                (update.events[k].load_error + reference.events[k].load_error) * reference.events[k].load);
    }
    EXPECT_EQ(update.rattlers, reference.rattlers);
    EXPECT_LT(update.max_load_error, 1e-12) << "a plain lattice's loads are accurate to round-off";
  }
}

}  // namespace
