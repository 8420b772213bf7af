// qrl::quasi_random_sites (conventions §2): allowed displacements, minimum distance, reproducibility.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "geometry/displacement.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "support/lattices.hpp"

namespace {

using qrl::test::lattice;
using qrl::QrlParameters;
using qrl::quasi_random_sites;

Eigen::Vector3d minimum_image(Eigen::Vector3d r, const Eigen::Vector3d& box) {
  for (int c = 0; c < 3; ++c) r[c] -= box[c] * std::nearbyint(r[c] / box[c]);
  return r;
}

// Site minus its FCC site, as a minimum image (the site may have been wrapped).
std::vector<Eigen::Vector3d> displacements(const QrlParameters& p, int realization) {
  const auto sites = quasi_random_sites(p, realization);
  const auto fcc = qrl::internal::fcc_sites(p.cells, p.d);
  const Eigen::Vector3d box = qrl::lattice_box(p);
  std::vector<Eigen::Vector3d> u;
  for (std::size_t i = 0; i < sites.size(); ++i) u.push_back(minimum_image(sites[i] - fcc[i], box));
  return u;
}

// Tolerance 1e-13·d: a displaced and wrapped coordinate carries rounding of a few ulps of the box
// side (here ≤ 10·√2·d), so u = site − FCC site is known to about 1e-14·d.
TEST(QuasiRandomSites, DisplacementsSatisfyTheThreeConditions) {
  for (double kdev : {0.1, 0.67, 0.95}) {
    const double d = 2.0;
    const QrlParameters p = lattice(10, kdev, 0.0, 1.7, d);
    const double a = d / std::sqrt(2.0);
    const double tol = 1e-13 * d;
    for (const Eigen::Vector3d& u : displacements(p, 3)) {
      for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j) {
          EXPECT_LE(std::abs(u[i] + u[j]) / std::sqrt(2.0), 0.5 * kdev * d + tol);
          EXPECT_LE(std::abs(u[i] - u[j]) / std::sqrt(2.0), 0.5 * kdev * d + tol);
        }
      EXPECT_GT(u.norm(), 0.5 * kdev * d - tol);
      EXPECT_LE(u.norm(), kdev * d / std::sqrt(2.0) + tol);
      EXPECT_GT(u.cwiseAbs().maxCoeff(), 0.5 * kdev * a - tol);
    }
  }
}

TEST(QuasiRandomSites, AreWrappedIntoTheBox) {
  const QrlParameters p = lattice(5, 0.9);
  const Eigen::Vector3d box = qrl::lattice_box(p);
  for (int r = 0; r < 4; ++r)
    for (const auto& x : quasi_random_sites(p, r))
      for (int c = 0; c < 3; ++c) {
        EXPECT_GE(x[c], 0.0);
        EXPECT_LT(x[c], box[c]);
      }
}

// Any two sites stay ≥ d_min = (1 − k_dev)·d apart (brute force over all pairs); the tolerance
// is the 1e-13·d rounding of the positions (see above).
TEST(QuasiRandomSites, KeepTheMinimumDistance) {
  for (double kdev : {0.67, 0.95}) {
    const QrlParameters p = lattice(5, kdev);
    const Eigen::Vector3d box = qrl::lattice_box(p);
    for (int r = 0; r < 3; ++r) {
      const auto x = quasi_random_sites(p, r);
      double nearest = 1e300;
      for (std::size_t i = 0; i < x.size(); ++i)
        for (std::size_t j = i + 1; j < x.size(); ++j)
          nearest = std::min(nearest, minimum_image(x[j] - x[i], box).norm());
      EXPECT_GE(nearest, (1 - kdev) * p.d - 1e-13) << "kdev " << kdev << " realization " << r;
    }
  }
}

TEST(QuasiRandomSites, KdevZeroIsThePerfectLatticeExactly) {
  const QrlParameters p = lattice(4, 0.0, 0.0, 1.7, 1.5);
  const auto fcc = qrl::internal::fcc_sites(4, 1.5);
  QrlParameters other_seed = p;
  other_seed.seed = 777;
  EXPECT_EQ(quasi_random_sites(p, 0), fcc);
  EXPECT_EQ(quasi_random_sites(p, 5), fcc);
  EXPECT_EQ(quasi_random_sites(other_seed, 0), fcc);
}

TEST(QuasiRandomSites, SameSeedGivesTheSameBits) {
  const QrlParameters p = lattice(6, 0.67);
  EXPECT_EQ(quasi_random_sites(p, 0), quasi_random_sites(p, 0));
  EXPECT_EQ(quasi_random_sites(p, 4), quasi_random_sites(p, 4));
}

// Pinned bits of the default seed (1), N = 3: the stream, the sampler and the site order together.
// Only IEEE-exact operations (+, −, ×, ÷, √) enter the positions, so every conforming compiler and
// standard library must reproduce them.
TEST(QuasiRandomSites, MatchPinnedBits) {
  const QrlParameters p = lattice(3, 0.67);
  const auto r0 = quasi_random_sites(p, 0);
  EXPECT_EQ(r0[0], Eigen::Vector3d(0x1.0dc146ea20385p+2, 0x1.0a53770018686p+2, 0x1.6e8ba99ca5b3ep-2));
  EXPECT_EQ(r0[1], Eigen::Vector3d(0x1.4fc5fa42be95bp-1, 0x1.2e60e69d3c311p-1, 0x1.5a5da064ac301p-2));
  EXPECT_EQ(r0[2], Eigen::Vector3d(0x1.82c43d001d0d8p-2, 0x1.68d721bb675a1p-4, 0x1.8775898c0fbdcp-1));
  const auto r1 = quasi_random_sites(p, 1);
  EXPECT_EQ(r1[107], Eigen::Vector3d(0x1.726e26df4ba35p+1, 0x1.9864c0c11ed78p+1, 0x1.c2be982196775p+1));
}

// Another seed or another realization moves every site differently (equal coordinates would need
// equal 53-bit draws).
TEST(QuasiRandomSites, OtherSeedOrRealizationGivesAnotherLattice) {
  const QrlParameters p = lattice(4, 0.67);
  QrlParameters q = p;
  q.seed = 2;
  const auto base = quasi_random_sites(p, 0);
  for (const auto& other : {quasi_random_sites(q, 0), quasi_random_sites(p, 1)}) {
    ASSERT_EQ(other.size(), base.size());
    for (std::size_t i = 0; i < base.size(); ++i) EXPECT_NE(other[i], base[i]) << "site " << i;
  }
}

// Each realization has its own stream: generating them in any order gives the same lattices.
TEST(QuasiRandomSites, RealizationsDoNotDependOnEvaluationOrder) {
  const QrlParameters p = lattice(3, 0.5);
  std::vector<std::vector<Eigen::Vector3d>> forward, backward(4);
  for (int r = 0; r < 4; ++r) forward.push_back(quasi_random_sites(p, r));
  for (int r = 3; r >= 0; --r) backward[r] = quasi_random_sites(p, r);
  EXPECT_EQ(forward, backward);
}

TEST(QuasiRandomSites, RefuseInvalidInput) {
  EXPECT_THROW(quasi_random_sites(lattice(3, 0.5), -1), qrl::InvalidInput);
  EXPECT_THROW(quasi_random_sites(lattice(3, 1.0), 0), qrl::InvalidInput);
  EXPECT_THROW(quasi_random_sites(lattice(3, -0.1), 0), qrl::InvalidInput);
  EXPECT_THROW(quasi_random_sites(lattice(1, 0.5), 0), qrl::InvalidInput);  // box √2 < 2·1.9
}

}  // namespace
