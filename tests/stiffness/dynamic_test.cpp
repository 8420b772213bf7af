// The paper's dynamic relaxation (qrl/cross_checks.hpp) against the exact static stiffness.
//
// Tolerances. Two sources of difference, both derived here and measured (N = 3, 4, 8):
//  1. Stopping. The run stops when every relevant stress component varied by less than
//     tol·|σ| (tol = 1e-8) over the last W = 1000 steps. Friction β = √(c_L·m) damps every
//     underdamped mode with the envelope e^{−βt/(2m)}, i.e. λ = β·dt/(2m) = 0.018 per step with
//     the paper's dt = 0.02π·√(0.33) = 0.036 (overdamped modes would be slower, but at N ≤ 8 the
//     softest acoustic mode, ω ≈ 2π/L·√(C44/ρ) ≳ 0.6, is still underdamped). If each later
//     window's range shrinks by e^{−λW}, the distance to the limit is at most
//     tol·|σ|·Σ_k e^{−kλW} = tol·|σ|/(e^{λW} − 1) ≈ 1e-8·e^{−18} — far below everything else.
//     (Measured: tol = 1e-6 and 1e-11 give the same C to 10 digits.)
//  2. Nonlinearity. σ(ε)/ε = C + ½·ε·∂²σ/∂ε² + …: one-sided differences differ from the linear
//     C by O(ε) relative. For a central spring with c = c_L·d/r0 and direction n, the stretch
//     under e_1 = ε is r0·(n1²ε + ½n1²(1 − n1²)ε² + …), which makes the energy-conjugate stress
//     (1 + (3/2)·⟨n1⁴(1 − n1²)⟩/⟨n1⁴⟩·ε) times the linear one, a relative O(ε) term with a
//     coefficient below 3/2; the virial (Cauchy) stress adds the factor J⁻¹·F per component,
//     another |ε| (σ_22 = P_22/(1 + ε)). Angle springs have the same kind of geometric
//     nonlinearity, with O(1) coefficients. So |C_dyn − C| ≤ 3·ε·max|C| is the one-sided bound
//     (measured: at most 1.3·ε relative to the entry, C_21 and C_31; C_66 ~ 0.01·ε).
//     Central differences (±ε) cancel the even terms: the error is ⅙·ε²·∂³σ/∂ε³/C = O(ε²)
//     ≈ 1e-8 with an O(1) coefficient (measured 9e-9; 100× more at ε = 1e-3): bound 1e-7.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

#include "qrl/cross_checks.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "support/lattices.hpp"
#include "support/enum_round_trip.hpp"

namespace {

using qrl::test::lattice;
using qrl::test::paper_dynamic_options;
using Case = qrl::test::SizeCase;


class DynamicAgainstStatic : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    params_ = lattice(GetParam().cells, 0.67, GetParam().cphi0);
    network_ = qrl::make_quasi_random_network(params_, 0);
    if (GetParam().cphi0 != 0) {
      ASSERT_GT(network_.angles().size(), 0u);
    }
    exact_ = qrl::static_stiffness(network_).C;
    scale_ = exact_.cwiseAbs().maxCoeff();
  }
  qrl::QrlParameters params_;
  qrl::Network network_;
  qrl::Matrix6d exact_;
  double scale_ = 0;
};

TEST_P(DynamicAgainstStatic, PaperLoadCasesOneSided) {
  const qrl::DynamicOptions o = paper_dynamic_options(params_);
  const qrl::DynamicResult r = qrl::dynamic_stiffness(network_, o);
  ASSERT_EQ(r.measured, (std::vector<int>{0, 5}));
  // Bound 2 above (one-sided nonlinearity); bound 1 (stopping) is negligible beside it.
  const double tol = 3 * o.strain * scale_;
  EXPECT_NEAR(r.columns(0, 0), exact_(0, 0), tol) << "C_11";
  EXPECT_NEAR(r.columns(1, 0), exact_(1, 0), tol) << "C_21";
  EXPECT_NEAR(r.columns(2, 0), exact_(2, 0), tol) << "C_31";
  EXPECT_NEAR(r.columns(5, 5), exact_(5, 5), tol) << "C_66";
  // The cubic tensor of the paper: C11 = C_11, C12 = mean(C_21, C_31), C44 = C_66.
  EXPECT_EQ(r.C(0, 0), r.columns(0, 0));
  EXPECT_EQ(r.C(1, 0), 0.5 * (r.columns(1, 0) + r.columns(2, 0)));
  EXPECT_EQ(r.C(3, 3), r.columns(5, 5));
  EXPECT_TRUE(std::isnan(r.columns(0, 1)));  // not measured
  ASSERT_EQ(r.runs.size(), 2u);
  for (const auto& run : r.runs) {
    EXPECT_LT(run.relative_change, o.tolerance);
    EXPECT_LT(run.steps, o.max_steps);
  }
  // The paper's Table 1: β = √(c_L·m), dt = 0.02π·√(d_min/d)·√(m/c_L).
  EXPECT_DOUBLE_EQ(r.friction, 1.0);
  EXPECT_DOUBLE_EQ(r.time_step, 0.02 * std::acos(-1.0) * std::sqrt(1 - 0.67));
}

TEST_P(DynamicAgainstStatic, CentralDifferencesAgreeToSecondOrder) {
  qrl::DynamicOptions o = paper_dynamic_options(params_);
  o.central_differences = true;
  const qrl::DynamicResult r = qrl::dynamic_stiffness(network_, o);
  ASSERT_EQ(r.runs.size(), 4u);
  // O(ε²) truncation ≈ 1e-8·max|C| (bound 2) plus the stopping error (bound 1, negligible).
  const double tol = 1e-7 * scale_;
  EXPECT_NEAR(r.columns(0, 0), exact_(0, 0), tol) << "C_11";
  EXPECT_NEAR(r.columns(1, 0), exact_(1, 0), tol) << "C_21";
  EXPECT_NEAR(r.columns(2, 0), exact_(2, 0), tol) << "C_31";
  EXPECT_NEAR(r.columns(5, 5), exact_(5, 5), tol) << "C_66";
  EXPECT_NEAR(r.columns(3, 0), exact_(3, 0), tol) << "C_41 (a small entry of a random lattice)";
}

INSTANTIATE_TEST_SUITE_P(Lattices, DynamicAgainstStatic,
                         ::testing::Values(Case{"bonds_N3", 3, 0.0}, Case{"bonds_N4", 4, 0.0},
                                           Case{"angles_N3", 3, 1.0}, Case{"angles_N4", 4, 1.0},
                                           Case{"negative_angles_N4", 4, -0.11}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Dynamic, AllLoadCasesGiveTheFullTensor) {
  const auto p = lattice(3, 0.67, 0.5);
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  const qrl::Matrix6d exact = qrl::static_stiffness(net).C;
  qrl::DynamicOptions o = paper_dynamic_options(p);
  o.load_cases = qrl::LoadCases::all;
  const qrl::DynamicResult r = qrl::dynamic_stiffness(net, o);
  ASSERT_EQ(r.runs.size(), 6u);
  const double scale = exact.cwiseAbs().maxCoeff();
  // One-sided bound 2 for every entry; the symmetrization averages two such errors.
  EXPECT_LT((r.C - exact).cwiseAbs().maxCoeff(), 3 * o.strain * scale);
  // C_IJ and C_JI come from different runs, each within the bound: asymmetry ≤ 2·3ε·max|C|.
  EXPECT_LT(r.asymmetry, 6 * o.strain * scale);
  EXPECT_TRUE(r.columns.allFinite());
}

TEST(Dynamic, ReferenceStressIsRoundOff) {
  const auto p = lattice(3, 0.67, 1.0);
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  qrl::DynamicOptions o = paper_dynamic_options(p);
  o.load_cases = qrl::LoadCases::paper;
  const qrl::DynamicResult r = qrl::dynamic_stiffness(net, o);
  // Each rest value is the initial length or angle computed from the same coordinates, so every
  // spring is off rest by a few ulps (~1e-15 relative): |σ(0)| ≲ 1e-15·Σk·r²/V ~ 1e-14·max|C|.
  EXPECT_LT(r.reference_stress.cwiseAbs().maxCoeff(), 1e-13 * r.C.cwiseAbs().maxCoeff());
}

TEST(Dynamic, PerfectLatticeNeedsNoRelaxation) {
  // k_dev = 0: every site is an inversion centre, the affine state is the equilibrium, the
  // stress is constant from step 0 and the first full window already meets the criterion.
  const auto p = lattice(3, 0.0, 0.0);
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  const qrl::DynamicOptions o = paper_dynamic_options(p);
  const qrl::DynamicResult r = qrl::dynamic_stiffness(net, o);
  for (const auto& run : r.runs) EXPECT_EQ(run.steps, o.window - 1);
  const double C11 = std::sqrt(2.0) + 2.0 + 2.0 * std::sqrt(6.0);  // conventions §7
  const double C12 = std::sqrt(2.0) / 2.0 + std::sqrt(6.0);
  EXPECT_NEAR(r.columns(0, 0), C11, 3 * o.strain * C11);  // one-sided bound 2
  EXPECT_NEAR(r.columns(1, 0), C12, 3 * o.strain * C11);
  EXPECT_NEAR(r.columns(5, 5), C12, 3 * o.strain * C11);
}

TEST(Dynamic, CheckpointsTraceTheRelaxation) {
  const auto p = lattice(3, 0.67, 0.0);
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  qrl::DynamicOptions o = paper_dynamic_options(p);
  o.record_history = true;
  o.checkpoint_interval = 50;
  std::vector<qrl::DynamicCheckpoint> seen;
  o.checkpoint = [&seen](const qrl::DynamicCheckpoint& c) { seen.push_back(c); };
  int messages = 0;
  o.progress = [&messages](const std::string&) { ++messages; };
  const qrl::DynamicResult r = qrl::dynamic_stiffness(net, o);
  ASSERT_EQ(seen.size(), r.history.size());
  EXPECT_GE(messages, 2);  // at least the end of each run
  size_t k = 0;
  for (const auto& run : r.runs) {
    long previous = -1;
    const size_t begin = k;
    for (; k < seen.size() && seen[k].voigt == run.voigt; ++k) {
      const auto& c = seen[k];
      EXPECT_GT(c.step, previous);
      previous = c.step;
      EXPECT_DOUBLE_EQ(c.time, static_cast<double>(c.step) * r.time_step);
      EXPECT_EQ(c.stress, r.history[k].stress);
      if (c.step < o.window - 1) {
        EXPECT_TRUE(std::isnan(c.relative_change));
      }
    }
    // The last checkpoint of a run is its final state; its estimate is the measured column.
    const auto& last = seen[k - 1];
    EXPECT_EQ(last.step, run.steps);
    EXPECT_EQ(last.stress, run.stress);
    EXPECT_EQ(last.column, r.columns.col(run.voigt));
    EXPECT_LT(last.relative_change, o.tolerance);
    // The estimate starts at the affine (Born) value and relaxes towards C: the first checkpoint
    // is farther from the final value than the last-but-one.
    ASSERT_GE(k - begin, 3u);
    const auto& first = seen[begin];
    EXPECT_EQ(first.step, 0);
    EXPECT_GT(std::abs(first.column(run.voigt) - last.column(run.voigt)),
              std::abs(seen[k - 2].column(run.voigt) - last.column(run.voigt)));
  }
  EXPECT_EQ(k, seen.size());
}

TEST(Dynamic, NetworkScalesWhenNotGiven) {
  // A network as if read from a file: c_L = median bond stiffness, d_min/d = c_L/k_max, so
  // dt = 0.02π·√(m/k_max) and β = √(c_L·m).
  const auto p = lattice(3, 0.67, 0.0);
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  std::vector<double> k;
  for (const auto& b : net.bonds()) k.push_back(b.stiffness);
  std::sort(k.begin(), k.end());
  const double median = k.size() % 2 ? k[k.size() / 2] : 0.5 * (k[k.size() / 2 - 1] + k[k.size() / 2]);
  qrl::DynamicOptions o;
  o.mass = 2.0;
  const qrl::DynamicResult r = qrl::dynamic_stiffness(net, o);
  EXPECT_DOUBLE_EQ(r.bond_stiffness, median);
  EXPECT_DOUBLE_EQ(r.friction, std::sqrt(median * 2.0));
  EXPECT_NEAR(r.time_step, 0.02 * std::acos(-1.0) * std::sqrt(2.0 / k.back()), 1e-15);
  // The stiffest bond is near d_min = (1 − k_dev)·d, so this step is close to the paper's.
  EXPECT_LT(r.time_step, 0.02 * std::acos(-1.0) * std::sqrt(2.0) * 1.2);
}

TEST(Dynamic, StepLimitIsAFailureNotAResult) {
  const auto p = lattice(3, 0.67, 0.0);
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  qrl::DynamicOptions o = paper_dynamic_options(p);
  o.max_steps = 1000;  // needs ~1800 steps at tol 1e-8
  EXPECT_THROW(qrl::dynamic_stiffness(net, o), qrl::SolverFailure);
}

TEST(Dynamic, TooLargeATimeStepIsReported) {
  const auto p = lattice(3, 0.67, 0.0);
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  qrl::DynamicOptions o = paper_dynamic_options(p);
  o.time_step = 2.0;  // leapfrog is stable for ω·dt < 2; here ω_max ≈ 6
  try {
    qrl::dynamic_stiffness(net, o);
    FAIL() << "expected qrl::SolverFailure";
  } catch (const qrl::SolverFailure& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
}

TEST(Dynamic, RefusesInvalidOptions) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.67, 0.0), 0);
  const auto refuse = [&net](auto change) {
    qrl::DynamicOptions o;
    change(o);
    EXPECT_THROW(qrl::dynamic_stiffness(net, o), qrl::InvalidInput);
  };
  refuse([](qrl::DynamicOptions& o) { o.strain = 0; });
  refuse([](qrl::DynamicOptions& o) { o.strain = std::numeric_limits<double>::quiet_NaN(); });
  refuse([](qrl::DynamicOptions& o) { o.strain = 0.5; });
  refuse([](qrl::DynamicOptions& o) { o.tolerance = 0; });
  refuse([](qrl::DynamicOptions& o) { o.max_steps = 10; });
  refuse([](qrl::DynamicOptions& o) { o.mass = -1; });
  refuse([](qrl::DynamicOptions& o) { o.friction = -1; });
  refuse([](qrl::DynamicOptions& o) { o.checkpoint_interval = 0; });
  // A network not at rest.
  qrl::Network moved(net.box());
  for (const auto& x : net.positions()) moved.add_particle(x);
  for (const auto& b : net.bonds()) moved.add_bond(b.i, b.j, 1.01 * b.rest_length, b.stiffness);
  EXPECT_THROW(qrl::dynamic_stiffness(moved), qrl::InvalidInput);
}

// --load-cases and the JSON's load_cases spell them so (qrl-stiffness's list is names_of).
TEST(Dynamic, LoadCaseNamesRoundTrip) {
  qrl::test::expect_names<qrl::LoadCases>({{qrl::LoadCases::paper, "paper"}, {qrl::LoadCases::all, "all"}},
                                          {"Paper", "six", ""});
}

}  // namespace
