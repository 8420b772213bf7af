#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <tuple>

#include "geometry/displacement.hpp"

namespace {

using qrl::internal::fcc_sites;

// The documented order: site 4·((cz·N + cy)·N + cx) + b at 2a·(cx, cy, cz) + a·basis[b]. Each
// coordinate is a·(integer), the same single multiplication fcc_sites does, so the comparison is
// exact.
TEST(FccSites, FollowTheDocumentedOrderExactly) {
  const int cells = 3;
  const double d = 1.7;
  const double a = d / std::sqrt(2.0);
  const std::array<std::array<int, 3>, 4> basis{{{0, 0, 0}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}}};
  const auto sites = fcc_sites(cells, d);
  ASSERT_EQ(sites.size(), 4u * cells * cells * cells);
  for (int cz = 0; cz < cells; ++cz)
    for (int cy = 0; cy < cells; ++cy)
      for (int cx = 0; cx < cells; ++cx)
        for (int b = 0; b < 4; ++b) {
          const auto& site = sites[4 * ((cz * cells + cy) * cells + cx) + b];
          EXPECT_EQ(site.x(), a * (2 * cx + basis[b][0]));
          EXPECT_EQ(site.y(), a * (2 * cy + basis[b][1]));
          EXPECT_EQ(site.z(), a * (2 * cz + basis[b][2]));
        }
}

// Independently of the order: the sites are exactly the set {a·(n, m, k) : n + m + k even,
// 0 ≤ n, m, k < 2N}, each once.
TEST(FccSites, AreExactlyTheEvenIntegerPointsOfTheBox) {
  const int cells = 4;
  const double d = 1.0;
  const double a = d / std::sqrt(2.0);
  std::set<std::tuple<int, int, int>> seen;
  for (const auto& site : fcc_sites(cells, d)) {
    const int n = static_cast<int>(std::lround(site.x() / a));
    const int m = static_cast<int>(std::lround(site.y() / a));
    const int k = static_cast<int>(std::lround(site.z() / a));
    EXPECT_EQ(site.x(), a * n);
    EXPECT_EQ(site.y(), a * m);
    EXPECT_EQ(site.z(), a * k);
    EXPECT_EQ((n + m + k) % 2, 0);
    for (int c : {n, m, k}) {
      EXPECT_GE(c, 0);
      EXPECT_LT(c, 2 * cells);
    }
    EXPECT_TRUE(seen.insert({n, m, k}).second) << "site repeated: " << n << " " << m << " " << k;
  }
  EXPECT_EQ(seen.size(), 4u * cells * cells * cells);
}

// Every site has 12 nearest neighbours at distance d, none closer, in the periodic box.
TEST(FccSites, HaveTwelveNearestNeighboursAtD) {
  const int cells = 3;
  const double d = 1.0;
  const double box = cells * std::sqrt(2.0) * d;
  const auto sites = fcc_sites(cells, d);
  for (std::size_t i = 0; i < sites.size(); ++i) {
    int neighbours = 0;
    double nearest = 1e300;
    for (std::size_t j = 0; j < sites.size(); ++j) {
      if (i == j) continue;
      Eigen::Vector3d r = sites[j] - sites[i];
      for (int c = 0; c < 3; ++c) r[c] -= box * std::nearbyint(r[c] / box);
      nearest = std::min(nearest, r.norm());
      // 1e-12: the sites carry rounding of a few ulps of the box side; shells are ≥ 0.4 d apart.
      if (std::abs(r.norm() - d) < 1e-12) ++neighbours;
    }
    EXPECT_EQ(neighbours, 12) << "site " << i;
    EXPECT_NEAR(nearest, d, 1e-12);
  }
}

}  // namespace
