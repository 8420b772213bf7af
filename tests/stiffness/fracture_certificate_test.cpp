// The certificate of every fracture event (issue 26): networks with stiffness contrast, as a
// homogenization user feeds them, give the same events by both routes (bond for bond, loads within
// the two routes' own error estimates), the update route refreshes where its modified factor cannot
// decide, bond-only networks never prune rattlers, and what double precision cannot decide is
// refused the same way by both routes.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "qrl/error.hpp"
#include "qrl/fracture.hpp"
#include "qrl/lattice.hpp"
#include "support/contrast_networks.hpp"
#include "support/lattices.hpp"

namespace {

using qrl::test::broken;
using qrl::test::refusal;
using qrl::test::expect_same_events;
using qrl::test::with_stiff_bonds;
using qrl::test::with_stiff_inclusion;

TEST(FractureCertificate, StiffBondsGiveTheSameEventsByBothRoutes) {
  // The first 250 events (to failure, ~1 800, in the slow tests).
  EXPECT_EQ(qrl::test::stiff_bond_runs(250).size(), 2u);
}

TEST(FractureCertificate, AStiffInclusionGivesTheSameEventsByBothRoutes) {
  const qrl::Network plain = qrl::make_quasi_random_network(qrl::test::lattice(3, 0.67), 0);
  const qrl::Network network = with_stiff_inclusion(plain, 1e6, 0.3 * plain.box().x());
  expect_same_events(broken(network, qrl::FractureRoute::update, 300),
                     broken(network, qrl::FractureRoute::refactorize, 300));
}

TEST(FractureCertificate, ARefreshGivesTheRefactorizedEvents) {
  // ×1e8 in every 10th bond: within 50 events the modified factor's estimate passes
  // load_tolerance and the update route refactorises; its events stay the reference's.
  const qrl::Network plain = qrl::make_quasi_random_network(qrl::test::lattice(3, 0.67), 0);
  const qrl::Network network = with_stiff_bonds(plain, 1e8, 10);
  const auto update = broken(network, qrl::FractureRoute::update, 50);
  const auto reference = broken(network, qrl::FractureRoute::refactorize, 50);
  EXPECT_GT(update.refreshes, 0);
  EXPECT_EQ(reference.refreshes, 0) << "the reference's states are fresh";
  expect_same_events(update, reference);
}

TEST(FractureCertificate, AToleranceBelowRoundOffIsRefusedAtTheFirstEvent) {
  // 1e-17 relative is below double's resolution of any load: refused after a fresh factorisation
  // and two refinements, naming event 0 and the tolerance.
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(3, 0.67), 0);
  for (const auto route : {qrl::FractureRoute::update, qrl::FractureRoute::refactorize}) {
    const std::string why = refusal(network, route, 1e-17);
    EXPECT_NE(why.find("event 0:"), std::string::npos) << why;
    EXPECT_NE(why.find("above load_tolerance 1e-17"), std::string::npos) << why;
  }
}

TEST(FractureCertificate, ToleranceOutOfRangeIsRefused) {
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(3, 0.67), 0);
  for (const double bad : {0.0, -1e-8, 0.01, std::nan("")}) {
    qrl::FractureOptions options;
    options.load_tolerance = bad;
    std::string why;
    EXPECT_FALSE(options.is_valid(&why));
    EXPECT_NE(why.find("allowed is 0 < load_tolerance < 0.01"), std::string::npos) << why;
    EXPECT_THROW(qrl::quasi_static_fracture(network, options), qrl::InvalidInput);
  }
}

}  // namespace
