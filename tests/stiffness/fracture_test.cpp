// Sequentially linear fracture: the closed form of the first break of perfect FCC, the two routes
// event by event, the event record against an independent static solve of the damaged network,
// the stop rules, rattler pruning, and bad options.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <cmath>
#include <ostream>
#include <string>
#include <utility>

#include "qrl/error.hpp"
#include "qrl/fracture.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "support/enum_round_trip.hpp"
#include "support/lattices.hpp"

namespace {

qrl::Network without_bonds(const qrl::Network& network, const std::vector<long>& broken) {
  std::vector<char> gone(network.bonds().size(), 0);
  for (const long b : broken) gone[static_cast<size_t>(b)] = 1;
  qrl::Network out(network.box());
  for (const auto& x : network.positions()) out.add_particle(x);
  for (size_t b = 0; b < network.bonds().size(); ++b)
    if (!gone[b]) {
      const auto& bond = network.bonds()[b];
      out.add_bond(bond.i, bond.j, bond.rest_length, bond.stiffness);
    }
  return out;
}

// Perfect FCC, N = 3, bonds to the 12 nearest neighbours only (a_cut 1.2 d: the second
// neighbours are at √2 d), every k = c_L·d/d = 1.
qrl::QrlParameters nearest_neighbour_fcc() {
  qrl::QrlParameters p = qrl::test::lattice(3, 0.0);
  p.a_cut = 1.2;
  p.L_min = 1.2;
  return p;
}

TEST(Fracture, FirstBreakOfPerfectFccIsTheClosedForm) {
  // Perfect FCC (k_dev = 0), nearest-neighbour bonds k = 1, d = 1, lattice constant a = √2: no
  // relaxation, C11 = 2k/a, C12 = C44 = k/a. Uniaxial stress s along x: ε11 = 3a·s/(4k),
  // ε22 = ε33 = −a·s/(4k); the bonds along (1, ±1, 0) and (1, 0, ±1) stretch by a·s/(4k), those
  // along (0, 1, ±1) shorten. So the first break is at s = 4k·ε_c/a = 2√2·ε_c, with
  // m·ε·m = ε11 = 3·ε_c and the modulus along x 1/S11 = 4k/(3a).
  const qrl::Network network = qrl::make_quasi_random_network(nearest_neighbour_fcc(), 0);
  qrl::FractureOptions options;
  options.max_breaks = 1;
  const qrl::FractureResult r = qrl::quasi_static_fracture(network, options);
  ASSERT_EQ(r.events.size(), 1u);
  const double eps = options.break_strain, a = std::sqrt(2.0);
  // Tolerances: the solve and the sum over 648 bonds round to ~1e-15 relative.
  ASSERT_EQ(network.bonds().size(), 6u * 108u);
  EXPECT_NEAR(r.events[0].load, 4 * eps / a, 1e-13 * eps);
  EXPECT_NEAR(r.events[0].stress_m, 4 * eps / a, 1e-13 * eps);
  EXPECT_NEAR(r.events[0].strain_m, 3 * eps, 1e-13 * eps);
  EXPECT_NEAR(r.events[0].modulus, 4 / (3 * a), 1e-13);
  EXPECT_NEAR(r.initial_modulus, 4 / (3 * a), 1e-13);
  // Ties: every bond along (1, ±1, 0) and (1, 0, ±1) reaches ε_c at once; the lowest index breaks.
  const auto& bond = network.bonds()[static_cast<size_t>(r.events[0].bond)];
  const Eigen::Vector3d n = network.minimum_image(network.positions()[bond.j] - network.positions()[bond.i]).normalized();
  EXPECT_NEAR(std::abs(n.x()), 1 / a, 1e-12);
  EXPECT_EQ(r.stop_reason, qrl::FractureStop::max_breaks);
}

TEST(Fracture, UniaxialStrainOfPerfectFccIsTheClosedForm) {
  // Uniaxial strain e along x: bonds along (1, ±1, 0), (1, 0, ±1) stretch by e/2, so the first
  // break is at e = 2·ε_c, with m·σ·m = C11·e = (2k/a)·2ε_c and the modulus C11 = 2k/a.
  const qrl::Network network = qrl::make_quasi_random_network(nearest_neighbour_fcc(), 0);
  qrl::FractureOptions options;
  options.load = qrl::FractureLoad::strain;
  options.max_breaks = 1;
  const qrl::FractureResult r = qrl::quasi_static_fracture(network, options);
  ASSERT_EQ(r.events.size(), 1u);
  const double eps = options.break_strain, a = std::sqrt(2.0);
  EXPECT_NEAR(r.events[0].load, 2 * eps, 1e-13 * eps);
  EXPECT_NEAR(r.events[0].strain_m, 2 * eps, 1e-13 * eps);
  EXPECT_NEAR(r.events[0].stress_m, 2 / a * 2 * eps, 1e-13 * eps);
  EXPECT_NEAR(r.events[0].modulus, 2 / a, 1e-13);
}

class Routes : public ::testing::TestWithParam<std::tuple<double, qrl::FractureLoad>> {};

TEST_P(Routes, GiveTheSameEventsAndTheStaticAnswer) {
  // N = 3 QRL (108 particles), with and without angle springs, both loads, along a direction off
  // the cube axes: 40 events, each route from its own numbers.
  const auto [cphi0, load] = GetParam();
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(3, 0.67, cphi0), 0);
  qrl::FractureOptions options;
  options.direction = Eigen::Vector3d(1, 2, 0.5);
  options.load = load;
  options.max_breaks = 40;
  options.route = qrl::FractureRoute::update;
  const qrl::FractureResult update = qrl::quasi_static_fracture(network, options);
  options.route = qrl::FractureRoute::refactorize;
  const qrl::FractureResult refactor = qrl::quasi_static_fracture(network, options);
  ASSERT_EQ(update.events.size(), refactor.events.size());
  ASSERT_GT(update.events.size(), 10u);
  for (size_t k = 0; k < update.events.size(); ++k) {
    const auto &u = update.events[k], &f = refactor.events[k];
    ASSERT_EQ(u.bond, f.bond) << "event " << k;
    // The updates carry round-off from event to event; 1e-9 relative is their residual
    // tolerance (1e-8 on the forces) squared-away by the variational C, with margin.
    EXPECT_NEAR(u.load, f.load, 1e-9 * std::abs(f.load)) << "event " << k;
    EXPECT_NEAR(u.modulus, f.modulus, 1e-9 * f.modulus) << "event " << k;
    EXPECT_EQ(u.rattlers, f.rattlers) << "event " << k;
  }
  EXPECT_EQ(update.stop_reason, refactor.stop_reason);
  // The modulus before the last event, against static_stiffness of the network without the
  // bonds broken until then (bonds only: angle springs go with their bonds otherwise).
  if (cphi0 == 0.0 && update.rattlers == 0) {
    std::vector<long> before(update.broken_bonds.begin(), update.broken_bonds.end() - 1);
    qrl::StaticOptions exact;
    exact.solver = qrl::LinearSolver::cholmod;
    const qrl::StiffnessResult s = qrl::static_stiffness(without_bonds(network, before), exact);
    const qrl::Matrix6d C = s.C;
    const Eigen::Vector3d m = options.direction.normalized();
    Eigen::Matrix<double, 6, 1> sigma;
    sigma << m.x() * m.x(), m.y() * m.y(), m.z() * m.z(), m.y() * m.z(), m.x() * m.z(), m.x() * m.y();
    Eigen::Matrix<double, 6, 1> g = sigma;
    g.tail<3>() *= 2;
    const double modulus = load == qrl::FractureLoad::stress ? 1.0 / sigma.dot(C.ldlt().solve(sigma)) : g.dot(C * g);
    EXPECT_NEAR(update.events.back().modulus, modulus, 1e-9 * modulus);
  }
}

INSTANTIATE_TEST_SUITE_P(Fracture, Routes,
                         ::testing::Combine(::testing::Values(0.0, 0.1),
                                            ::testing::Values(qrl::FractureLoad::stress, qrl::FractureLoad::strain)));

TEST(Fracture, BreaksToFailureAndStopsOnTheModulus) {
  // N = 3 broken until the modulus along x is below 1e-3 of the initial one; removing springs
  // never stiffens a network, so the modulus before each break is at most the one before.
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(3), 0);
  qrl::FractureOptions options;
  const qrl::FractureResult r = qrl::quasi_static_fracture(network, options);
  EXPECT_EQ(r.stop_reason, qrl::FractureStop::modulus);
  EXPECT_LT(r.final_modulus, options.stop_fraction * r.initial_modulus);
  EXPECT_GT(r.strength, 0);
  EXPECT_GE(r.peak_event, 0);
  EXPECT_LE(r.max_residual, options.residual_tolerance);
  for (size_t k = 1; k < r.events.size(); ++k) EXPECT_LE(r.events[k].modulus, r.events[k - 1].modulus * (1 + 1e-12));
}

// The peak rule (FractureStopRule::peak) against the run to failure: the events up to the stop
// are the same computation, so when no later event beats the peak the strength, the peak event
// and the strain at peak are the same bits, and the run is shorter.
struct PeakCase {
  const char* name;
  int cells;
  double kdev, cphi0;
};

void PrintTo(const PeakCase& c, std::ostream* os) {
  *os << c.name << " (N = " << c.cells << ", k_dev " << c.kdev << ", c_phi0 = " << c.cphi0 << ")";
}

class PeakRule : public ::testing::TestWithParam<PeakCase> {};

TEST_P(PeakRule, GivesTheStrengthOfTheRunToFailureBitForBit) {
  const PeakCase c = GetParam();
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(c.cells, c.kdev, c.cphi0), 0);
  for (const Eigen::Vector3d& m : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1, 2, 0.5)}) {
    qrl::FractureOptions options;
    options.direction = m;
    const qrl::FractureResult failure = qrl::quasi_static_fracture(network, options);
    options.stop_rule = qrl::FractureStopRule::peak;
    const qrl::FractureResult peak = qrl::quasi_static_fracture(network, options);
    EXPECT_TRUE(qrl::fracture_failed(failure.stop_reason)) << qrl::to_string(failure.stop_reason);
    EXPECT_EQ(peak.stop_reason, qrl::FractureStop::past_peak) << m.transpose();
    EXPECT_FALSE(qrl::fracture_failed(peak.stop_reason));
    EXPECT_EQ(peak.strength, failure.strength) << m.transpose();
    EXPECT_EQ(peak.peak_event, failure.peak_event) << m.transpose();
    EXPECT_EQ(peak.strain_at_peak, failure.strain_at_peak) << m.transpose();
    ASSERT_LT(peak.events.size(), failure.events.size()) << m.transpose();
    // The rule as documented at the stop: the peak is at least peak_window events back, and the
    // modulus now is below 0.9 of the peak event's.
    ASSERT_GE(static_cast<long>(peak.events.size()), options.peak_window);
    EXPECT_LE(peak.peak_event, static_cast<long>(peak.events.size()) - options.peak_window - 1);
    const qrl::FractureEvent& next = failure.events[peak.events.size()];  // the first event not run
    EXPECT_LT(next.modulus, options.peak_modulus_fraction * failure.events[static_cast<size_t>(failure.peak_event)].modulus);
    for (size_t k = 0; k < peak.events.size(); ++k) ASSERT_EQ(peak.events[k].bond, failure.events[k].bond) << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Fracture, PeakRule,
                         ::testing::Values(PeakCase{"QRL", 3, 0.67, 0.0}, PeakCase{"QRL", 3, 0.67, 0.5},
                                           PeakCase{"QRL", 4, 0.67, 0.0}, PeakCase{"QRL", 4, 0.67, 0.5},
                                           PeakCase{"FCC", 3, 0.0, 0.0}, PeakCase{"FCC", 3, 0.0, 0.5},
                                           PeakCase{"FCC", 4, 0.0, 0.0}, PeakCase{"FCC", 4, 0.0, 0.5}));

// Why peak_modulus_fraction is 0.5, not 0.9: perfect FCC along <100> (N = 4) sags for hundreds
// of events after its first peak while one bond family breaks, then the next family rises to
// 1.21x that peak; at 0.9 the rule stops in the sag, at the default it waits.
TEST(Fracture, PeakRuleWaitsOutTheSagOfPerfectFcc) {
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(4, 0.0), 0);
  qrl::FractureOptions options;
  const qrl::FractureResult failure = qrl::quasi_static_fracture(network, options);
  options.stop_rule = qrl::FractureStopRule::peak;
  options.peak_modulus_fraction = 0.9;
  const qrl::FractureResult early = qrl::quasi_static_fracture(network, options);
  EXPECT_EQ(early.stop_reason, qrl::FractureStop::past_peak);
  EXPECT_EQ(early.peak_event, 0);
  EXPECT_GT(failure.strength, 1.2 * early.strength);
  options.peak_modulus_fraction = qrl::FractureOptions().peak_modulus_fraction;
  const qrl::FractureResult peak = qrl::quasi_static_fracture(network, options);
  EXPECT_EQ(peak.stop_reason, qrl::FractureStop::past_peak);
  EXPECT_EQ(peak.strength, failure.strength);
  EXPECT_EQ(peak.peak_event, failure.peak_event);
}

TEST(Fracture, StopReasonsSayWhetherTheSpecimenFailed) {
  // Each reason by its name as the JSON and CSV spell it, through from_string and back.
  const std::pair<const char*, bool> reasons[] = {{"modulus", true},
                                                  {"no bond in tension", true},
                                                  {"max breaks", false},
                                                  {"past peak", false},
                                                  {"lost definiteness", false}};
  for (const auto& [name, failed] : reasons) {
    qrl::FractureStop reason = qrl::FractureStop::max_breaks;
    ASSERT_TRUE(qrl::from_string(name, &reason)) << name;
    EXPECT_STREQ(qrl::to_string(reason), name);
    EXPECT_EQ(qrl::fracture_failed(reason), failed) << name;
  }
  qrl::FractureStop untouched = qrl::FractureStop::past_peak;
  EXPECT_FALSE(qrl::from_string("max_breaks", &untouched));
  EXPECT_EQ(untouched, qrl::FractureStop::past_peak);
  qrl::test::expect_names<qrl::FractureStopRule>(
      {{qrl::FractureStopRule::failure, "failure"}, {qrl::FractureStopRule::peak, "peak"}}, {"peaks", ""});
  EXPECT_EQ(qrl::FractureOptions().stop_rule, qrl::FractureStopRule::failure);
}

TEST(Fracture, PrunesAMechanismAndItsSpringsCarryNoLoad) {
  // A bond under tension is always part of a state of self-stress, so breaking one never leaves
  // a mechanism by itself; its angle springs can. Nearest-neighbour FCC plus one particle p held
  // by a bond to particle i and two angle springs at i, (p, i, k) and (p, i, l): three
  // constraints for three degrees of freedom, so p carries no load and changes nothing. (i, k)
  // is the lattice's first break; the angle spring (p, i, k) goes with it, which leaves p a
  // mechanism: p is pruned with its bond and its other angle spring, and every event is the
  // plain lattice's.
  const qrl::Network lattice = qrl::make_quasi_random_network(nearest_neighbour_fcc(), 0);
  qrl::FractureOptions options;
  options.max_breaks = 20;
  const qrl::FractureResult plain = qrl::quasi_static_fracture(lattice, options);
  const auto& first = lattice.bonds()[static_cast<size_t>(plain.events[0].bond)];
  const int i = first.i, k = first.j;
  int l = -1;
  for (const auto& b : lattice.bonds())
    if (b.i == i && b.j != k) {
      l = b.j;
      break;
    }
  ASSERT_GE(l, 0);
  qrl::Network network = lattice;
  const Eigen::Vector3d xi = lattice.positions()[static_cast<size_t>(i)];
  const int p = network.add_particle(xi + 0.5 * Eigen::Vector3d(0.6, 0.3, 0.74).normalized());
  const Eigen::Vector3d arm = network.positions()[static_cast<size_t>(p)] - xi;
  auto angle_to = [&](int j) {
    const Eigen::Vector3d other = lattice.minimum_image(lattice.positions()[static_cast<size_t>(j)] - xi);
    return std::atan2(arm.cross(other).norm(), arm.dot(other));
  };
  network.add_bond(i, p, arm.norm(), 1.0);
  network.add_angle(i, p, k, angle_to(k), 0.5);
  network.add_angle(i, p, l, angle_to(l), 0.5);
  for (const auto route : {qrl::FractureRoute::update, qrl::FractureRoute::refactorize}) {
    options.route = route;
    const qrl::FractureResult r = qrl::quasi_static_fracture(network, options);
    ASSERT_EQ(r.events.size(), plain.events.size());
    EXPECT_EQ(r.rattlers, 1);
    EXPECT_EQ(r.events[0].springs_removed, 4);  // (i, k), (p, i, k), then p's bond and (p, i, l)
    for (size_t e = 0; e < r.events.size(); ++e) {
      EXPECT_EQ(r.events[e].bond, plain.events[e].bond) << "event " << e;
      // p's springs carry nothing: the same moduli and loads to the round-off of the solves.
      EXPECT_NEAR(r.events[e].modulus, plain.events[e].modulus, 1e-10 * plain.events[e].modulus);
      EXPECT_NEAR(r.events[e].load, plain.events[e].load, 1e-10 * plain.events[e].load);
    }
  }
}

// Issue 25: the direction is normalised at any finite scale. (1e-160, 0, 0) gave |m| = 1.0000056
// (its squared norm subnormal), (1e154, 1e154, 0) an overflowed norm and "no stiffness along the
// load direction", (1e-170, 1e-170, 0) a norm of 0 and a refusal. A power of two times a plain
// direction (and 1e-160 times a unit axis) must give that direction's run bit for bit: the
// normalisation scales by a power of two, which commutes with rounding.
TEST(Fracture, DirectionOfAnyFiniteScaleGivesItsUnitDirection) {
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(3), 0);
  auto run = [&](const Eigen::Vector3d& direction) {
    qrl::FractureOptions options;
    options.direction = direction;
    options.max_breaks = 3;
    return qrl::quasi_static_fracture(network, options);
  };
  const Eigen::Vector3d diagonal(1, 1, 0), skew(1, 2, 0.5);
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> same_run[] = {
      {{1e-160, 0, 0}, Eigen::Vector3d::UnitX()},
      {std::ldexp(1.0, -570) * diagonal, diagonal},  // |m|² = 2^-1139: 0
      {std::ldexp(1.0, 520) * diagonal, diagonal},   // |m|² = 2^1041: inf
      {std::ldexp(1.0, -1000) * skew, skew}};
  for (const auto& [scaled, plain] : same_run) {
    const qrl::FractureResult expected = run(plain), r = run(scaled);
    EXPECT_EQ(r.direction, expected.direction) << scaled.transpose();
    EXPECT_EQ(r.initial_modulus, expected.initial_modulus) << scaled.transpose();
    EXPECT_EQ(r.strength, expected.strength) << scaled.transpose();
  }
  // The issue's own values, not powers of two: (x, x, 0)/|(x, x, 0)| is 1/√2 to the roundings of
  // the square (2^-53 relative, half of it through the root), the root and the division (2^-53
  // each): 2.5·2^-53 relative at most, below 2^-52 absolute at 0.71.
  for (const double x : {1e154, 1e-170}) {
    const Eigen::Vector3d m = run(x * diagonal).direction;
    EXPECT_NEAR(m.x(), std::sqrt(0.5), std::ldexp(1.0, -52)) << x;
    EXPECT_EQ(m.x(), m.y());
    EXPECT_EQ(m.z(), 0.0);
  }
}

TEST(Fracture, RefusesBadOptions) {
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(3), 0);
  auto refused = [&](auto change, const std::string& word) {
    qrl::FractureOptions options;
    change(options);
    try {
      qrl::quasi_static_fracture(network, options);
      ADD_FAILURE() << word << " accepted";
    } catch (const qrl::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  refused([](qrl::FractureOptions& o) { o.direction.setZero(); }, "direction");
  refused([](qrl::FractureOptions& o) { o.direction.x() = NAN; }, "direction");
  refused([](qrl::FractureOptions& o) { o.break_strain = 0; }, "break_strain");
  refused([](qrl::FractureOptions& o) { o.break_strain = 1; }, "break_strain");
  refused([](qrl::FractureOptions& o) { o.stop_fraction = 1.5; }, "stop_fraction");
  refused([](qrl::FractureOptions& o) { o.max_breaks = 0; }, "max_breaks");
  refused([](qrl::FractureOptions& o) { o.peak_modulus_fraction = 0; }, "peak_modulus_fraction = 0 is out of range: allowed is 0 < peak_modulus_fraction < 1");
  refused([](qrl::FractureOptions& o) { o.peak_modulus_fraction = 1; }, "peak_modulus_fraction");
  refused([](qrl::FractureOptions& o) { o.peak_modulus_fraction = NAN; }, "peak_modulus_fraction");
  refused([](qrl::FractureOptions& o) { o.peak_stress_fraction = -0.5; }, "peak_stress_fraction = -0.5 is out of range: allowed is 0 < peak_stress_fraction < 1");
  refused([](qrl::FractureOptions& o) { o.peak_stress_fraction = 1; }, "peak_stress_fraction");
  refused([](qrl::FractureOptions& o) { o.peak_window = 0; }, "peak_window = 0 is out of range: allowed is >= 1");
  refused([](qrl::FractureOptions& o) { o.stop_rule = static_cast<qrl::FractureStopRule>(7); }, "stop_rule");
  // --load and --route take these names (qrl-fracture's lists are names_of).
  qrl::test::expect_names<qrl::FractureLoad>({{qrl::FractureLoad::stress, "stress"}, {qrl::FractureLoad::strain, "strain"}},
                                             {"shear", ""});
  qrl::test::expect_names<qrl::FractureRoute>({{qrl::FractureRoute::automatic, "auto"},
                                               {qrl::FractureRoute::update, "update"},
                                               {qrl::FractureRoute::refactorize, "refactorize"}});
}

}  // namespace
