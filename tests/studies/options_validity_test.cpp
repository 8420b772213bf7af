// Every options struct of the studies has is_valid (as Ceres's Options::IsValid): the defaults are
// valid, each invalid field is refused with its name, value and range, and the study refuses the
// same options before any work with that message as qrl::InvalidInput.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <tuple>

#include "qrl/calibration.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/sweep.hpp"

namespace {

// is_valid is false with a message containing `names`, and `run` throws InvalidInput with it.
template <class Options>
void expect_refused(const Options& options, const std::string& names, const std::function<void()>& run) {
  std::string why;
  ASSERT_FALSE(options.is_valid(&why)) << names;
  EXPECT_NE(why.find(names), std::string::npos) << why;
  EXPECT_FALSE(options.is_valid());  // *why is optional
  try {
    run();
    ADD_FAILURE() << "not refused: " << names;
  } catch (const qrl::InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()), why);
  }
}

TEST(OptionsValidity, LatticeParametersSayTheFirstOutOfRange) {
  EXPECT_TRUE(qrl::QrlParameters().is_valid());
  qrl::QrlParameters p;
  p.kdev = 1.0;
  expect_refused(p, "kdev = 1 is out of range: allowed is 0 <= kdev < 1", [&] { qrl::validate(p); });
}

// validate() checks each real parameter against its range in qrl::allowed (the table the tools'
// options and the Python docstrings state): a value at an excluded bound, or just past an
// included one, is refused with the range's text; the bound itself is taken when included.
TEST(OptionsValidity, LatticeRangesAreTheTablesRanges) {
  struct Field {
    const qrl::RealRange& range;
    double qrl::QrlParameters::*member;
  };
  const Field fields[] = {{qrl::allowed::kdev, &qrl::QrlParameters::kdev},
                          {qrl::allowed::d, &qrl::QrlParameters::d},
                          {qrl::allowed::c_L, &qrl::QrlParameters::c_L},
                          {qrl::allowed::c_phi0, &qrl::QrlParameters::c_phi0}};
  for (const Field& f : fields) {
    for (const auto& [bound, included, outward] :
         {std::tuple{f.range.lower, f.range.lower_included, -1.0}, std::tuple{f.range.upper, f.range.upper_included, 1.0}}) {
      qrl::QrlParameters p;
      p.*f.member = bound;
      std::string why;
      EXPECT_EQ(p.is_valid(&why), included) << f.range.text << " at " << bound << ": " << why;
      p.*f.member = std::nextafter(bound, outward * HUGE_VAL);
      EXPECT_FALSE(p.is_valid(&why)) << f.range.text;
      EXPECT_NE(why.find(f.range.text), std::string::npos) << why;
    }
  }
  qrl::QrlParameters p;
  p.a_cut = 0;
  std::string why;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find(qrl::allowed::a_cut.text), std::string::npos) << why;
  p.a_cut = HUGE_VAL;
  EXPECT_FALSE(p.is_valid());
}

TEST(OptionsValidity, EnsembleRefusesBeforeAnyWork) {
  EXPECT_TRUE(qrl::EnsembleOptions().is_valid());
  qrl::EnsembleOptions o;
  o.realizations = 0;
  expect_refused(o, "realizations = 0", [&] { qrl::run_ensemble(o); });
  o = {};
  o.threads = -1;
  expect_refused(o, "threads = -1", [&] { qrl::run_ensemble(o); });
  o = {};
  o.lattice.cells = 0;
  expect_refused(o, "cells = 0", [&] { qrl::run_ensemble(o); });
  o = {};
  o.solver.cg_tolerance = 0;
  expect_refused(o, "cg_tolerance = 0", [&] { qrl::run_ensemble(o); });
}

TEST(OptionsValidity, SweepRefusesBeforeAnyWork) {
  qrl::SweepOptions o;
  o.values = {0.5, 0.6};
  EXPECT_TRUE(o.is_valid());
  o.values.clear();
  expect_refused(o, "the sweep has no values", [&] { qrl::run_sweep(o); });
  o.values = {0.5, 0.5};
  expect_refused(o, "strictly monotone (0.5 then 0.5)", [&] { qrl::run_sweep(o); });
  o.values = {0.5, 0.6};
  o.ensemble.realizations = 0;
  expect_refused(o, "realizations = 0", [&] { qrl::run_sweep(o); });
  o.ensemble.realizations = 1;
  o.ensemble.solver.cg_max_iterations = 0;
  expect_refused(o, "cg_max_iterations = 0", [&] { qrl::run_sweep(o); });
}

TEST(OptionsValidity, CalibrationRefusesBeforeAnyWork) {
  EXPECT_TRUE(qrl::CalibrationOptions().is_valid());
  qrl::CalibrationOptions o;
  o.target_nu = 0.5;
  expect_refused(o, "nu = 0.5 is out of range", [&] { qrl::calibrate(o); });
  o = {};
  o.find_kdev = true;
  o.kdev_lower = 0.8;
  expect_refused(o, "the k_dev bracket [0.8, 0.8]", [&] { qrl::calibrate(o); });
  o = {};
  o.lattice.cells = 0;
  expect_refused(o, "cells = 0", [&] { qrl::calibrate(o); });
  o = {};
  o.solver.cg_tolerance = 2;
  expect_refused(o, "cg_tolerance = 2", [&] { qrl::calibrate(o); });
}

}  // namespace
