#include "qrl/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"

namespace {

// Small lattices (N = 4, 256 particles; CHOLMOD) and few realizations keep each test to seconds.
qrl::CalibrationOptions small(double nu) {
  qrl::CalibrationOptions o;
  o.lattice.cells = 4;
  o.realizations = 4;
  o.target_nu = nu;
  return o;
}

qrl::EnsembleResult recompute(const qrl::CalibrationResult& r, std::uint64_t seed) {
  qrl::EnsembleOptions e;
  e.lattice = r.lattice;
  e.lattice.seed = seed;
  e.realizations = r.realizations;
  return qrl::run_ensemble(e);
}

qrl::Statistic stat(const qrl::EnsembleResult& e, const std::string& name) {
  for (size_t k = 0; k < e.names.size(); ++k)
    if (e.names[k] == name) return e.statistics[k];
  ADD_FAILURE() << "no " << name;
  return {};
}

// The round trip: the returned parameters reproduce the achieved moduli exactly with the same
// seed (common random numbers), and within the statistical error with other realizations.
void check_round_trip(const qrl::CalibrationOptions& o, const qrl::CalibrationResult& r) {
  ASSERT_TRUE(r.converged);
  EXPECT_LE(std::abs(r.nu.mean - o.target_nu), 5 * o.nu_tolerance) << r.nu.mean;
  const auto same = recompute(r, o.lattice.seed);
  EXPECT_NEAR(stat(same, "nu").mean, r.nu.mean, 1e-10);
  EXPECT_NEAR(stat(same, "eta").mean, r.eta.mean, 1e-10);
  EXPECT_NEAR(stat(same, "E").mean, r.E.mean, 1e-9 * r.E.mean);
  const auto other = recompute(r, o.lattice.seed + 1000);
  const double s = std::hypot(stat(other, "nu").sem, r.nu.sem);
  EXPECT_LE(std::abs(stat(other, "nu").mean - o.target_nu), 4 * s + 5 * o.nu_tolerance)
      << "other seed: nu " << stat(other, "nu").mean << " +- " << stat(other, "nu").sem;
}

TEST(Calibration, BelowNu0ByAngularStiffness) {
  auto o = small(0.15);
  o.target_E = 30e9;
  o.lattice.d = 1e-3;
  const auto r = qrl::calibrate(o);
  EXPECT_EQ(r.branch, "cphi0");
  EXPECT_GT(r.lattice.c_phi0, 0);
  EXPECT_LT(r.lattice.c_phi0, o.cphi0_max);
  EXPECT_EQ(r.lattice.L_min, o.lmin_for_cphi0);
  EXPECT_NEAR(r.nu0, 0.255, 0.01);
  EXPECT_NEAR(r.E.mean, 30e9, 1e-6 * 30e9);
  // Moduli are in c_L/d: c_L (N/m) = E·d / E(c_L = 1, d = 1) ~ 30e9·1e-3/7.
  EXPECT_GT(r.lattice.c_L, 1e6);
  EXPECT_LT(r.lattice.c_L, 1e7);
  check_round_trip(o, r);
  const std::string cmd = qrl::stiffness_command(r, o.solver);
  EXPECT_NE(cmd.find("--cphi0 "), std::string::npos) << cmd;
  EXPECT_NE(cmd.find("--realizations 4"), std::string::npos) << cmd;
}

TEST(Calibration, AboveNu0ByAngleShell) {
  const auto o = small(0.3);
  const auto r = qrl::calibrate(o);
  EXPECT_EQ(r.branch, "lmin");
  EXPECT_EQ(r.lattice.c_phi0, o.cphi0_for_lmin);
  EXPECT_LT(r.lattice.L_min, r.lattice.a_cut);
  EXPECT_EQ(r.lattice.c_L, 1.0);  // no target E: c_L kept
  check_round_trip(o, r);
}

TEST(Calibration, FindsTheIsotropicKdev) {
  auto o = small(0.2);
  o.find_kdev = true;  // bracket [0.5, 0.8]: η's shallow minimum near 1 lies inside
  const auto r = qrl::calibrate(o);
  ASSERT_TRUE(r.kdev_rule == "crossing" || r.kdev_rule == "minimum") << r.kdev_rule;
  EXPECT_GT(r.lattice.kdev, o.kdev_lower);
  EXPECT_LT(r.lattice.kdev, o.kdev_upper);
  double eta_at = NAN, eta_lower = NAN;
  for (const auto& e : r.evaluations)
    if (e.stage == "kdev") {
      if (std::abs(e.lattice.kdev - r.lattice.kdev) < 1e-12) eta_at = e.eta.mean;
      if (e.lattice.kdev == o.kdev_lower) eta_lower = e.eta.mean;
    }
  ASSERT_FALSE(std::isnan(eta_at));
  EXPECT_GT(eta_lower, 1.0);
  if (r.kdev_rule == "crossing")
    EXPECT_NEAR(eta_at, 1.0, 2e-3);
  else
    EXPECT_GE(eta_at, 1.0);
  EXPECT_EQ(r.branch, "cphi0");
  EXPECT_EQ(r.lattice.kdev, r.evaluations.back().lattice.kdev);
}

TEST(Calibration, RefusesUnreachableTargetsWithTheRange) {
  for (double nu : {0.49, -0.5}) {
    try {
      qrl::calibrate(small(nu));
      ADD_FAILURE() << "nu = " << nu << " was accepted";
    } catch (const qrl::InvalidInput& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("not reachable"), std::string::npos) << m;
      EXPECT_NE(m.find("<= nu <="), std::string::npos) << m;
      EXPECT_NE(m.find("cphi0 = 5"), std::string::npos) << m;
    }
  }
  // Outside what an isotropic solid allows: refused before any solve.
  EXPECT_THROW(qrl::calibrate(small(0.5)), qrl::InvalidInput);
  EXPECT_THROW(qrl::calibrate(small(-1.0)), qrl::InvalidInput);
  auto o = small(0.2);
  o.realizations = 0;
  EXPECT_THROW(qrl::calibrate(o), qrl::InvalidInput);
}

}  // namespace
