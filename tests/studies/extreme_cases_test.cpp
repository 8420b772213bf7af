// Stiff and extreme cases of the static stiffness (issue 4 §5): each is either solved accurately,
// shown against an independent check, or refused with a clear message. The same cases, at N = 4
// and with more diagnostics, make the report docs/extreme_cases.md (the study
// src/studies/extreme_cases.hpp, run by tools/qrl_extreme.cpp); its lattice, comparison and
// stability bisection are used here too.
//
// Independent check. extended_precision_stiffness (src/studies/extended_precision.hpp) assembles
// H, Ξ and B in long double straight from the network and solves with a dense long-double
// Cholesky: independent of mechanics/linear_response, CHOLMOD and CG, with unit round-off
// 5.4e-20, so for our purposes it is exact.
//
// Tolerances against it. A backward-stable Cholesky perturbs ΞᵀH⁻¹Ξ by at most κ(H)·c·ε_mach of
// the Born scale (ε_mach = 2.2e-16), i.e. relative to max|C| by κ(H)·ε_mach·max|B|/max|C|.
// With non-negative stiffnesses, H = Σ k·g⊗g and the rounding of each term is relative to that
// term, which removes most of κ in practice. Measured (N = 4, realization 0) κ(H) and
// max|B|/max|C|, worst-case bound 10·κ·ε·B/C, and the measured agreement:
//   k_dev 0 … 0.99, no angles   κ 4e2 … 8e2,  B/C ≈ 1     bound 2e-12   measured ≤ 5e-15
//   c_phi0 = 10                  κ 2e3,        B/C 2.7     bound 1e-11   measured 3e-15
//   c_phi0 = 1e3                 κ 2e4,        B/C 34      bound 1.5e-9  measured 2e-14
//   c_phi0 = 1e6                 κ 3.5e6,      B/C 279     bound 2e-6    measured 4e-12
//   c_phi0 = 0.999·c_C* (< 0)    κ 5e3,        B/C 1.2     bound 1e-11   measured 2e-14
// The tests use 1e-12 where the bound is that small, and elsewhere 100× the measurement (still
// orders of magnitude inside the worst case): an error in the assembly or the solve would show
// as O(1e-3) or more.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>

#include "qrl/cross_checks.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "studies/extended_precision.hpp"
#include "studies/extreme_cases.hpp"

namespace {

using qrl::internal::cubic_part;
using qrl::internal::min_eigenvalue;
using qrl::relative_difference;

// The study's case lattice (a_cut = 1.9 d), realization 0 of seed 1. Without angle springs
// (c_phi0 = 0) L_min plays no part.
qrl::QrlParameters lattice(int cells, double kdev, double cphi0 = 0.0, double lmin = 1.7) {
  return qrl::internal::extreme_lattice(cells, 1, kdev, cphi0, lmin);
}

qrl::StaticOptions cholmod() {
  qrl::StaticOptions o;
  o.solver = qrl::LinearSolver::cholmod;
  return o;
}

qrl::StaticOptions cg(double tolerance) {
  qrl::StaticOptions o;
  o.solver = qrl::LinearSolver::cg;
  o.cg_tolerance = tolerance;
  return o;
}

// ---------------------------------------------------------------------------------------------
// k_dev from the perfect lattice to almost touching sites (d_min = 0.01 d).

class KdevExtremes : public ::testing::TestWithParam<double> {};

TEST_P(KdevExtremes, AccurateAgainstLongDoubleAndCg) {
  const double kdev = GetParam();
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, kdev), 0);
  const qrl::StiffnessResult r = qrl::static_stiffness(net, cholmod());
  const auto ld = qrl::internal::extended_precision_stiffness(net);
  ASSERT_TRUE(ld.positive_definite);
  // κ(H) ≤ 1e3 here: see the header (bound 2e-12, measured ≤ 5e-15).
  const double kappa = qrl::internal::hessian_condition(net);
  EXPECT_GT(kappa, 1.0);
  EXPECT_LT(kappa, 1e3);
  EXPECT_LT(relative_difference(r.C, ld.C), 1e-12);
  EXPECT_GT(r.diagnostics.min_eigenvalue_C, 0);
  if (r.diagnostics.relaxed) {
    // Backward-stable solve: ‖HU − Ξ‖/‖Ξ‖ ~ κ·ε_mach at worst, ~1e-15 measured.
    EXPECT_LT(r.diagnostics.residual, 1e-13);
    EXPECT_GT(r.diagnostics.rcond, 1e-3);
    // CG's error in C is quadratic in its residual (1e-24·κ): round-off of both solves only.
    EXPECT_LT(relative_difference(qrl::static_stiffness(net, cg(1e-12)).C, r.C), 1e-12);
  }
  if (kdev < 1e-6) {
    // conventions §7: the perfect FCC has C = C_Born in closed form. At k_dev = 1e-9 the Born term
    // moves linearly with the site displacements (≤ 0.71·k_dev·d), the relaxation term only
    // quadratically (1e-18): a few × k_dev.
    const qrl::Matrix6d exact = qrl::internal::perfect_fcc_stiffness();
    EXPECT_LT(relative_difference(r.C, exact), kdev == 0 ? 1e-13 : 10 * kdev);
    EXPECT_FALSE(r.diagnostics.relaxed);  // Ξ is round-off (k_dev 0) or O(k_dev): C = Born
    EXPECT_LT(relative_difference(ld.born, exact), kdev == 0 ? 1e-15 : 10 * kdev);
  }
}

std::string kdev_name(const ::testing::TestParamInfo<double>& info) {
  static const char* const names[] = {"0", "1e_9", "0_5", "0_9", "0_97", "0_99"};
  return std::string("kdev_") + names[info.index];
}

INSTANTIATE_TEST_SUITE_P(Amplitudes, KdevExtremes,
                         ::testing::Values(0.0, 1e-9, 0.5, 0.9, 0.97, 0.99), kdev_name);

// ---------------------------------------------------------------------------------------------
// Stiff angle springs: c_phi0 = 10, 1e3, 1e6 c_L d² (L_min = 1.7 d).

struct Stiff {
  const char* name;
  double cphi0;
  double ld_tolerance;  // see the header: 1e-12, or 100× the measurement
};

// Printed by name in test listings (gtest would print the struct's bytes).
void PrintTo(const Stiff& c, std::ostream* os) { *os << c.name << " (c_phi0 = " << c.cphi0 << ")"; }

class StiffAngles : public ::testing::TestWithParam<Stiff> {};

TEST_P(StiffAngles, AccurateAgainstLongDoubleAndCg) {
  const Stiff c = GetParam();
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.67, c.cphi0), 0);
  ASSERT_GT(net.angles().size(), 0u);
  const qrl::StiffnessResult r = qrl::static_stiffness(net, cholmod());
  const auto ld = qrl::internal::extended_precision_stiffness(net);
  ASSERT_TRUE(ld.positive_definite);
  EXPECT_LT(relative_difference(r.C, ld.C), c.ld_tolerance);
  EXPECT_LT(r.diagnostics.residual, 1e-13);
  EXPECT_GT(r.diagnostics.min_eigenvalue_C, 0);
  // rcond follows κ: (min/max diagonal of L)² ≤ 1/κ-ish, ~6e-7 at c_phi0 = 1e6.
  EXPECT_LT(r.diagnostics.rcond, c.cphi0 >= 1e6 ? 1e-5 : 1.0);
  // CG converges (more iterations as √κ grows) to the same C: quadratic error in the residual
  // plus round-off, the same bound as LD.
  qrl::StaticOptions o = cg(1e-12);
  EXPECT_LT(relative_difference(qrl::static_stiffness(net, o).C, r.C), c.ld_tolerance);
  // Strong angle springs drive ν towards −1 (they resist shape change, not dilation).
  const qrl::Moduli m = qrl::analyze(r.C);
  if (c.cphi0 >= 1e3) {
    EXPECT_LT(m.nu, -0.5);
  }
}

INSTANTIATE_TEST_SUITE_P(Stiffness, StiffAngles,
                         ::testing::Values(Stiff{"cphi0_10", 10.0, 1e-12},
                                           Stiff{"cphi0_1e3", 1e3, 1e-12},
                                           Stiff{"cphi0_1e6", 1e6, 1e-9}),
                         [](const auto& info) { return std::string(info.param.name); });

// The central difference's O(ε²) error has a coefficient that grows with stiff angle springs
// (the relaxation it has to capture is a large cancellation, B/C ≈ 279 at c_phi0 = 1e6): at
// ε = 1e-4 it is ~1e-4 relative, not ε² = 1e-8. The nonlinear cross-check extrapolates it away
// (differences at ε and 2ε, issue 25): the correction it applies (truncation_error) is that
// truncation — quartered by halving ε — and what remains is O(ε⁴) ≈ truncation²·O(10) plus the
// least-squares tolerance (~1e-10 relative force, ×B/C).
TEST(StiffAngles, NonlinearExtrapolationRemovesTheLargeTruncation) {
  const qrl::Network net = qrl::make_quasi_random_network(lattice(3, 0.67, 1e6), 0);
  const qrl::Matrix6d exact = cubic_part(qrl::static_stiffness(net, cholmod()).C);
  double error[2], truncation[2];
  const double eps[2] = {1e-4, 5e-5};
  for (int k = 0; k < 2; ++k) {
    qrl::NonlinearOptions o;
    o.strain = eps[k];
    o.formulation = qrl::NonlinearFormulation::least_squares;
    const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, o);
    error[k] = relative_difference(r.C, exact);
    truncation[k] = r.truncation_error;
  }
  EXPECT_GT(truncation[0], 1e-6);                      // far above 5·ε² = 5e-8
  EXPECT_NEAR(truncation[0] / truncation[1], 4.0, 0.5);  // quadratic in ε
  EXPECT_LT(error[0], 1e-2 * truncation[0]);
  EXPECT_LT(error[1], 1e-2 * truncation[1]);
}

// ---------------------------------------------------------------------------------------------
// Negative angle springs stepped towards instability. Two thresholds (see qrl/stiffness.hpp):
// H stops being positive definite at c_H*; before that, as H's softest mode goes to zero, a mode
// that couples to strain makes ΞᵀH⁻¹Ξ grow without bound, so C loses positive definiteness first,
// at c_C* ≥ c_H*. static_stiffness refuses both (UnstableLattice), with different messages.

enum class Verdict { accepted, c_indefinite, hessian_indefinite, other };

Verdict verdict(const qrl::Network& net, std::string* message = nullptr) {
  try {
    qrl::static_stiffness(net, cholmod());
    return Verdict::accepted;
  } catch (const qrl::UnstableLattice& e) {
    const std::string what = e.what();
    if (message != nullptr) *message = what;
    if (what.find("Hessian is not positive definite") != std::string::npos)
      return Verdict::hessian_indefinite;
    if (what.find("stiffness C is not positive definite") != std::string::npos)
      return Verdict::c_indefinite;
    return Verdict::other;
  }
}

class NegativeAngles : public ::testing::TestWithParam<double> {
 protected:
  qrl::Network at(double cphi0) const {
    return qrl::make_quasi_random_network(lattice(4, 0.67, cphi0, GetParam()), 0);
  }
};

TEST_P(NegativeAngles, AccurateUpToTheThresholdAndRefusedBeyond) {
  // Bisection (30 halvings) for c_C*, the least negative c_phi0 that static refuses.
  double hi = 0.0, lo = -2.0;
  ASSERT_EQ(verdict(at(hi)), Verdict::accepted);
  ASSERT_NE(verdict(at(lo)), Verdict::accepted);
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi);
    (verdict(at(mid)) == Verdict::accepted ? hi : lo) = mid;
  }
  const double critical = lo;
  EXPECT_LT(critical, 0.0);
  EXPECT_GT(critical, -1.0);

  // Just on the stable side: accurate, and the long-double check agrees (κ(H) ≈ 5e3 there: the
  // header's bound 1e-11, measured 2e-14).
  const qrl::Network stable = at(0.999 * critical);
  const qrl::StiffnessResult r = qrl::static_stiffness(stable, cholmod());
  const auto ld = qrl::internal::extended_precision_stiffness(stable);
  ASSERT_TRUE(ld.positive_definite);
  EXPECT_LT(relative_difference(r.C, ld.C), 1e-11);
  EXPECT_GT(min_eigenvalue(ld.C), 0);
  EXPECT_LT(r.diagnostics.residual, 1e-13);
  EXPECT_EQ(r.diagnostics.stability, qrl::Stability::cholesky);  // automatic picks CHOLMOD to prove it

  // Just beyond (the bisection's bracket is 2e-9 wide; 1.001 is well past it): refused, and the
  // long-double computation agrees that the lattice is unstable (C or H not positive definite).
  const qrl::Network beyond = at(1.001 * critical);
  std::string message;
  EXPECT_NE(verdict(beyond, &message), Verdict::accepted);
  EXPECT_NE(verdict(beyond), Verdict::other) << message;
  const auto ld_beyond = qrl::internal::extended_precision_stiffness(beyond);
  EXPECT_TRUE(!ld_beyond.positive_definite || !(min_eigenvalue(ld_beyond.C) > 0));

  // Far beyond: the Hessian itself is indefinite, in long double too.
  const qrl::Network far = at(2.0 * critical);
  EXPECT_EQ(verdict(far, &message), Verdict::hessian_indefinite) << message;
  EXPECT_FALSE(qrl::internal::extended_precision_stiffness(far).positive_definite);
}

INSTANTIATE_TEST_SUITE_P(ShellBounds, NegativeAngles, ::testing::Values(1.7, 1.0),
                         [](const auto& info) {
                           return std::string(info.index == 0 ? "lmin_1_7" : "lmin_1_0");
                         });

// The study's two thresholds (40 halvings each) at N = 3: c_C* ≥ c_H*, both negative, CHOLMOD's
// verdict on H flipping across c_H*, and the long-double computation confirming both.
class StabilityThresholds : public ::testing::TestWithParam<double> {};

TEST_P(StabilityThresholds, StiffnessLosesDefinitenessBeforeTheHessian) {
  const double lmin = GetParam();
  qrl::internal::ExtremeStudyOptions options;
  options.cells = 3;
  const qrl::internal::StabilityThreshold t = qrl::internal::stability_threshold(options, 3, lmin);
  ASSERT_FALSE(std::isnan(t.hessian)) << t.note;
  ASSERT_FALSE(std::isnan(t.stiffness)) << t.note;
  EXPECT_LT(t.hessian, 0.0);
  EXPECT_GE(t.stiffness, t.hessian);
  EXPECT_LT(t.stiffness, 0.0);
  EXPECT_EQ(t.ld, "H: yes, C: yes");
  EXPECT_TRUE(t.note.empty()) << t.note;
  auto at = [&](double cphi0) { return qrl::make_quasi_random_network(lattice(3, 0.67, cphi0, lmin), 0); };
  EXPECT_TRUE(qrl::internal::hessian_positive_definite(at(0.999 * t.hessian)));
  EXPECT_FALSE(qrl::internal::hessian_positive_definite(at(1.001 * t.hessian)));
  EXPECT_EQ(verdict(at(0.999 * t.stiffness)), Verdict::accepted);
  EXPECT_EQ(verdict(at(1.001 * t.stiffness)), Verdict::c_indefinite);
  // κ(H) is finite on the stable side and undefined (NaN) once H is indefinite.
  EXPECT_GT(qrl::internal::hessian_condition(at(0.999 * t.hessian)), 1.0);
  EXPECT_TRUE(std::isnan(qrl::internal::hessian_condition(at(2.0 * t.hessian))));
  EXPECT_FALSE(std::isnan(t.nu_near));
}

INSTANTIATE_TEST_SUITE_P(ShellBounds, StabilityThresholds, ::testing::Values(1.7, 1.0),
                         [](const auto& info) {
                           return std::string(info.index == 0 ? "lmin_1_7" : "lmin_1_0");
                         });

TEST(NegativeAngles, PaperValueIsUnstableWithAWideShell) {
  // SPEC §8: with c_phi0 = −0.11 the Hessian is indefinite already at L_min = 1.4 d; at 1.0 d
  // there are many more (negative) angle springs.
  const qrl::Network net = qrl::make_quasi_random_network(lattice(4, 0.67, -0.11, 1.0), 0);
  EXPECT_EQ(verdict(net), Verdict::hessian_indefinite);
  EXPECT_FALSE(qrl::internal::extended_precision_stiffness(net).positive_definite);
}

// ---------------------------------------------------------------------------------------------
// Under-coordinated: a_cut just above d_min = (1 − k_dev)·d and below d.

class ShortCutoff : public ::testing::TestWithParam<double> {};

TEST_P(ShortCutoff, RefusedAsFloppyByEverySolver) {
  qrl::QrlParameters p = lattice(3, 0.67);
  p.a_cut = GetParam();
  p.L_min = p.a_cut;
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  for (const qrl::StaticOptions& o : {cholmod(), cg(1e-8), qrl::StaticOptions{}}) {
    try {
      qrl::static_stiffness(net, o);
      ADD_FAILURE() << "a_cut = " << p.a_cut << " accepted";
    } catch (const qrl::UnstableLattice& e) {
      EXPECT_NE(std::string(e.what()).find("fewer than 3 springs"), std::string::npos) << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cutoffs, ShortCutoff, ::testing::Values(0.34, 0.95),
                         [](const auto& info) {
                           return std::string(info.index == 0 ? "acut_0_34" : "acut_0_95");
                         });

// ---------------------------------------------------------------------------------------------
// Units: d, c_L and m scaled by 1e-9 and 1e9. C is in c_L/d; the dynamic path's dt ∝ √(m/c_L)
// and β ∝ √(c_L·m) make its trajectory the same in reduced variables.

struct Units {
  const char* name;
  double d, cL, m;
};

void PrintTo(const Units& u, std::ostream* os) {
  *os << u.name << " (d × " << u.d << ", c_L × " << u.cL << ", m × " << u.m << ")";
}

class ScaledUnits : public ::testing::TestWithParam<Units> {};

TEST_P(ScaledUnits, ResultsScaleExactly) {
  const Units u = GetParam();
  const qrl::QrlParameters base = lattice(3, 0.67, 1.0, 1.7);  // bonds and angle springs
  qrl::QrlParameters p = base;
  p.d = u.d;
  p.c_L = u.cL;
  const qrl::Network net0 = qrl::make_quasi_random_network(base, 0);
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  const double unit = u.cL / u.d;
  // Positions are d·(site) rounded once, stiffnesses c_L·(…) rounded once: C·d/c_L agrees to the
  // relative round-off of the geometry times the relaxation's sensitivity, ≪ 1e-12.
  const qrl::StiffnessResult r0 = qrl::static_stiffness(net0);
  const qrl::StiffnessResult r = qrl::static_stiffness(net);
  EXPECT_LT(relative_difference(r.C / unit, r0.C), 1e-12);
  EXPECT_LT(r.diagnostics.residual, 1e-13);
  // The same through CG: its absolute floor and stopping test are relative to the network's own
  // scale.
  EXPECT_LT(relative_difference(qrl::static_stiffness(net, cg(1e-10)).C / unit, r0.C), 1e-12);
  if (u.m != 1.0 || u.cL != 1.0) {
    qrl::DynamicOptions o;
    o.bond_stiffness = base.c_L;
    o.dmin_over_d = 1 - base.kdev;
    const qrl::DynamicResult d0 = qrl::dynamic_stiffness(net0, o);
    o.bond_stiffness = u.cL;
    o.mass = u.m;
    const qrl::DynamicResult d = qrl::dynamic_stiffness(net, o);
    // One rounding of dt, β and m per step: the trajectories agree to ~1e-13 and stop together.
    EXPECT_LT(relative_difference(d.C / unit, d0.C), 1e-9);
    EXPECT_EQ(d.total_steps, d0.total_steps);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scales, ScaledUnits,
    ::testing::Values(Units{"d_1e_9", 1e-9, 1, 1}, Units{"d_1e9", 1e9, 1, 1},
                      Units{"cL_1e_9", 1, 1e-9, 1}, Units{"cL_1e9", 1, 1e9, 1},
                      Units{"m_1e_9", 1, 1, 1e-9}, Units{"m_1e9", 1, 1, 1e9},
                      Units{"all_1e_9", 1e-9, 1e-9, 1e-9}, Units{"all_1e9", 1e9, 1e9, 1e9}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
