#include <gtest/gtest.h>

#include <cmath>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"

namespace {

qrl::Matrix6d isotropic(double lambda, double mu) {
  qrl::Matrix6d C = qrl::Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) C(i, j) = lambda + (i == j ? 2.0 * mu : 0.0);
    C(i + 3, i + 3) = mu;
  }
  return C;
}

// All comparisons below are exact formulas evaluated in double precision; a few ulps of the
// O(1) inputs (1e-13 absolute) covers the rounding of the 6x6 inverse.
constexpr double kRound = 1e-13;

TEST(Moduli, IsotropicMaterialHasEtaOneAndKnownModuli) {
  const double E = 2.5, nu = 0.3;
  const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  const qrl::Moduli m = qrl::analyze(isotropic(lambda, mu));
  EXPECT_NEAR(m.eta, 1.0, kRound);
  EXPECT_NEAR(m.E, E, kRound);
  EXPECT_NEAR(m.nu, nu, kRound);
  EXPECT_NEAR(m.E_H, E, kRound);
  EXPECT_NEAR(m.nu_H, nu, kRound);
  EXPECT_NEAR(m.K_V, m.K_R, kRound);
  EXPECT_NEAR(m.G_V, m.G_R, kRound);
  EXPECT_NEAR(m.A_U, 0.0, kRound);
}

TEST(Moduli, PerfectFccReferenceValues) {
  // conventions §7: C11 = √2 + 2 + 2√6, C12 = C44 = √2/2 + √6 → η ≈ 1.224295, ν ≈ 0.275210.
  const double C11 = std::sqrt(2.0) + 2.0 + 2.0 * std::sqrt(6.0);
  const double C12 = std::sqrt(2.0) / 2.0 + std::sqrt(6.0);
  const qrl::Moduli m = qrl::analyze_cubic(C11, C12, C12);
  EXPECT_NEAR(m.eta, 1.224295, 5e-7);  // the SPEC quotes 7 significant digits
  EXPECT_NEAR(m.nu, 0.275210, 5e-7);
  // Cubic: Voigt and Reuss bulk moduli coincide, (C11 + 2 C12)/3.
  EXPECT_NEAR(m.K_V, (C11 + 2 * C12) / 3, kRound * 10);
  EXPECT_NEAR(m.K_R, (C11 + 2 * C12) / 3, kRound * 10);
  EXPECT_GT(m.A_U, 0.0);
}

TEST(Moduli, CubicShearAveragesMatchClosedForms) {
  const double C11 = 5.0, C12 = 2.0, C44 = 3.0;
  const qrl::Moduli m = qrl::analyze_cubic(C11, C12, C44);
  EXPECT_NEAR(m.G_V, (C11 - C12 + 3 * C44) / 5, kRound);
  EXPECT_NEAR(m.G_R, 5 * (C11 - C12) * C44 / (4 * C44 + 3 * (C11 - C12)), kRound);
}

TEST(Moduli, NonPositiveDefiniteStiffnessIsRefused) {
  EXPECT_THROW(qrl::analyze(isotropic(1.0, -0.1)), qrl::UnstableLattice);
  EXPECT_THROW(qrl::analyze(qrl::Matrix6d::Zero()), qrl::UnstableLattice);
}

TEST(Moduli, PaperConstantsAreTheAppliedColumnsEntries) {
  // A C with no symmetry: the paper's constants are C_11, (C_21 + C_31)/2, C_66, nothing else.
  qrl::Matrix6d C;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) C(i, j) = 10 * i + j + 1;
  const qrl::PaperConstants p = qrl::paper_constants(C);
  EXPECT_EQ(p.C11, 1.0);
  EXPECT_EQ(p.C12, 0.5 * (11.0 + 21.0));
  EXPECT_EQ(p.C44, 56.0);
  const qrl::PaperConstants q = qrl::paper_constants(qrl::cubic_tensor(5, 2, 3));
  EXPECT_EQ(q.C11, 5.0);
  EXPECT_EQ(q.C12, 2.0);
  EXPECT_EQ(q.C44, 3.0);
}

TEST(Moduli, FromPaperConstantsTheAveragesAreNotMeasured) {
  const double C11 = 7.7, C12 = 2.7, C44 = 2.5;
  const qrl::Moduli cubic = qrl::analyze_cubic(C11, C12, C44);
  const qrl::Moduli m = qrl::analyze_paper({C11, C12, C44});
  EXPECT_EQ(m.C11, C11);
  EXPECT_EQ(m.C12, C12);
  EXPECT_EQ(m.C44, C44);
  EXPECT_NEAR(m.eta, cubic.eta, kRound);
  EXPECT_NEAR(m.E, cubic.E, kRound);
  EXPECT_NEAR(m.nu, cubic.nu, kRound);
  for (double v : {m.K_V, m.G_V, m.K_R, m.G_R, m.K_H, m.G_H, m.E_H, m.nu_H, m.A_U}) EXPECT_TRUE(std::isnan(v));
  // Scaled like analyze: constants near the top of the double range do not overflow E.
  const qrl::Moduli big = qrl::analyze_paper({C11 * 1e300, C12 * 1e300, C44 * 1e300});
  EXPECT_NEAR(big.E / 1e300, cubic.E, 1e-12 * cubic.E);
  EXPECT_NEAR(big.eta, cubic.eta, kRound);
}

TEST(Moduli, PaperConstantsOfNoStableCubicMaterialAreRefused) {
  EXPECT_THROW(qrl::analyze_paper({2.0, 3.0, 1.0}), qrl::UnstableLattice);   // C11 < C12
  EXPECT_THROW(qrl::analyze_paper({2.0, -1.5, 1.0}), qrl::UnstableLattice);  // C11 + 2·C12 < 0
  EXPECT_THROW(qrl::analyze_paper({2.0, 1.0, 0.0}), qrl::UnstableLattice);   // C44 = 0
  EXPECT_THROW(qrl::analyze_paper({2.0, 1.0, std::nan("")}), qrl::UnstableLattice);
}

TEST(Statistics, NotMeasuredStaysNotMeasured) {
  const qrl::Statistic s = qrl::summarize({1.0, std::nan(""), 3.0});
  EXPECT_TRUE(std::isnan(s.mean) && std::isnan(s.std) && std::isnan(s.sem));
  const qrl::Statistic one = qrl::summarize({std::nan("")});
  EXPECT_TRUE(std::isnan(one.std)) << "one unmeasured sample has no spread of 0";
}

TEST(Statistics, MeanStdAndStandardError) {
  const qrl::Statistic s = qrl::summarize({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.std, std::sqrt(5.0 / 3.0), 1e-15);
  EXPECT_NEAR(s.sem, std::sqrt(5.0 / 3.0) / 2.0, 1e-15);
  const qrl::Statistic one = qrl::summarize({7.0});
  EXPECT_EQ(one.mean, 7.0);
  EXPECT_EQ(one.std, 0.0);
}

// The accuracy measure: the largest entry of the difference over the largest of the reference
// (exact here: powers of two).
TEST(Moduli, RelativeDifferenceIsTheLargestEntryOverTheReferencesLargest) {
  const qrl::Matrix6d reference = qrl::cubic_tensor(8.0, 2.0, 4.0);
  qrl::Matrix6d a = reference;
  a(5, 5) += 0.5;
  a(0, 1) -= 0.25;
  EXPECT_EQ(qrl::relative_difference(a, reference), 0.5 / 8.0);
  EXPECT_EQ(qrl::relative_difference(reference, reference), 0.0);
}

}  // namespace
