// qrl::connect_springs and qrl::make_quasi_random_network (conventions §3).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "support/lattices.hpp"

namespace {

using qrl::test::lattice;
using qrl::Network;
using qrl::SpringRules;

constexpr double pi = 3.14159265358979323846;

SpringRules rules(double cutoff, double angle_min = 0.0, double c_phi0 = 0.0, double c_L = 1.0,
                  double d = 1.0) {
  SpringRules r;
  r.cutoff = cutoff;
  r.angle_min = angle_min;
  r.c_phi0 = c_phi0;
  r.c_L = c_L;
  r.d = d;
  return r;
}

using Triple = std::array<int, 3>;

// The reference: O(N²) pairs and O(N·27·shell²) triangles over explicit periodic images, written
// from conventions §3's definitions and sharing no code with connect_springs.
struct Reference {
  std::map<std::pair<int, int>, double> bonds;  // (i < j) → rest length
  // Distinct triangles of the infinite periodic lattice with all three sides in the shell, as
  // their sorted particle indices, with multiplicity (several triangles could share indices).
  std::map<Triple, int> triangles;
  // The rejected reading: i < j < k whose three pairwise *minimum-image* distances are in the shell.
  std::set<Triple> minimum_image_triples;
};

Reference brute_force(const Eigen::Vector3d& box, const std::vector<Eigen::Vector3d>& x,
                      const SpringRules& r) {
  const Network geometry(box);  // for its minimum_image, the convention of the network format
  const int n = static_cast<int>(x.size());
  const double cutoff2 = r.cutoff * r.cutoff, angle_min2 = r.angle_min * r.angle_min;
  const auto in_shell = [&](double length2) { return length2 > angle_min2 && length2 < cutoff2; };
  Reference ref;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double length2 = geometry.minimum_image(x[j] - x[i]).squaredNorm();
      if (length2 < cutoff2) ref.bonds[{i, j}] = std::sqrt(length2);
    }
  if (r.c_phi0 == 0.0 || r.angle_min >= r.cutoff) return ref;

  std::vector<std::vector<bool>> shell_pair(n, std::vector<bool>(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      shell_pair[i][j] = i != j && in_shell(geometry.minimum_image(x[j] - x[i]).squaredNorm());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k)
        if (shell_pair[i][j] && shell_pair[i][k] && shell_pair[j][k]) ref.minimum_image_triples.insert({i, j, k});

  // A point of the infinite lattice: particle index and image shift of its copy in the box (the
  // nearest images of a copy in the box lie within one shift).
  std::vector<Eigen::Vector3d> in_box(x);
  for (auto& p : in_box)
    for (int c = 0; c < 3; ++c) p[c] -= box[c] * std::floor(p[c] / box[c]);
  using Point = std::tuple<int, int, int, int>;
  const auto position = [&](const Point& p) {
    const auto [index, sx, sy, sz] = p;
    return Eigen::Vector3d(in_box[index] + box.cwiseProduct(Eigen::Vector3d(sx, sy, sz)));
  };
  std::set<std::array<Point, 3>> distinct;  // triangles up to a translation by box vectors
  for (int i = 0; i < n; ++i) {
    std::vector<Point> shell;
    for (int j = 0; j < n; ++j)
      for (int sx = -1; sx <= 1; ++sx)
        for (int sy = -1; sy <= 1; ++sy)
          for (int sz = -1; sz <= 1; ++sz) {
            const Point p{j, sx, sy, sz};
            if (in_shell((position(p) - in_box[i]).squaredNorm())) shell.push_back(p);
          }
    for (std::size_t a = 0; a < shell.size(); ++a)
      for (std::size_t b = a + 1; b < shell.size(); ++b) {
        if (!in_shell((position(shell[b]) - position(shell[a])).squaredNorm())) continue;
        std::array<Point, 3> t{Point{i, 0, 0, 0}, shell[a], shell[b]};
        std::sort(t.begin(), t.end());
        const auto [i0, x0, y0, z0] = t[0];
        for (auto& [index, sx, sy, sz] : t) {
          sx -= x0;
          sy -= y0;
          sz -= z0;
        }
        distinct.insert(t);
      }
  }
  for (const auto& t : distinct) ++ref.triangles[{std::get<0>(t[0]), std::get<0>(t[1]), std::get<0>(t[2])}];
  return ref;
}

// Checks `net` against the reference: the same bonds with the same rest lengths (exactly: both are
// √ of the same squared minimum image) and stiffness c_L·d/r0; the same triangles, each with its
// three corners; every angle equal to the law-of-cosines angle of the triangle's bond lengths (so
// its arms are the sides of a closed triangle) and stiffness c_phi0·(min arm/d)².
void expect_matches_reference(const Network& net, const Reference& ref, const SpringRules& r) {
  ASSERT_EQ(net.bonds().size(), ref.bonds.size());
  std::map<std::pair<int, int>, double> length;
  for (std::size_t b = 0; b < net.bonds().size(); ++b) {
    const qrl::Bond& bond = net.bonds()[b];
    ASSERT_LT(bond.i, bond.j);
    if (b > 0) {
      const qrl::Bond& prev = net.bonds()[b - 1];
      ASSERT_LT(std::make_pair(prev.i, prev.j), std::make_pair(bond.i, bond.j)) << "bonds not sorted";
    }
    const auto it = ref.bonds.find({bond.i, bond.j});
    ASSERT_NE(it, ref.bonds.end()) << "extra bond " << bond.i << "-" << bond.j;
    EXPECT_EQ(bond.rest_length, it->second);
    EXPECT_DOUBLE_EQ(bond.stiffness, r.c_L * r.d / it->second);
    length[{bond.i, bond.j}] = bond.rest_length;
  }

  std::map<Triple, int> triangles;
  ASSERT_EQ(net.angles().size() % 3, 0u);
  for (std::size_t a = 0; a < net.angles().size(); a += 3) {
    const qrl::AngleSpring* corner = &net.angles()[a];
    Triple t{corner[0].vertex, corner[0].arm1, corner[0].arm2};
    std::sort(t.begin(), t.end());
    ++triangles[t];
    double sum = 0;
    std::set<int> vertices;
    for (int c = 0; c < 3; ++c) {
      const qrl::AngleSpring& s = corner[c];
      Triple u{s.vertex, s.arm1, s.arm2};
      std::sort(u.begin(), u.end());
      ASSERT_EQ(u, t) << "corners of one triangle are consecutive";
      vertices.insert(s.vertex);
      const auto side = [&](int p, int q) { return length.at({std::min(p, q), std::max(p, q)}); };
      const double l1 = side(s.vertex, s.arm1), l2 = side(s.vertex, s.arm2), opposite = side(s.arm1, s.arm2);
      // Law of cosines vs atan2 of the arms: both round at ~1e-16 relative; shell angles are far
      // from 0 and π, where acos would lose accuracy.
      EXPECT_NEAR(s.rest_angle, std::acos((l1 * l1 + l2 * l2 - opposite * opposite) / (2 * l1 * l2)), 1e-12);
      const double shorter = std::min(l1, l2) / r.d;
      EXPECT_DOUBLE_EQ(s.stiffness, r.c_phi0 * shorter * shorter);
      sum += s.rest_angle;
    }
    EXPECT_EQ(vertices.size(), 3u);
    EXPECT_NEAR(sum, pi, 1e-12);
  }
  EXPECT_EQ(triangles, ref.triangles);
}

std::vector<Eigen::Vector3d> uniform_points(const Eigen::Vector3d& box, int n, unsigned seed) {
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector3d> x(n);
  for (auto& p : x)
    for (int c = 0; c < 3; ++c) p[c] = box[c] * unit(engine);
  return x;
}

// Issue 25: generation polls the interrupt check in each of its five passes (sites, bond search,
// bond merge, triangles, angle springs): a check that never asks to stop changes nothing, and one
// that asks at its k-th call stops the generator with qrl::Interrupted for every k up to the
// number of polls of a whole run. N = 12 with angle springs: 6912 particles, two chunks each pass.
TEST(ConnectSprings, GenerationPollsTheInterruptCheckInEveryPass) {
  const qrl::QrlParameters p = lattice(12, 0.67, 1.0, 1.7);
  std::atomic<int> polls{0};
  const Network polled = qrl::make_quasi_random_network(p, 0, [&] { return ++polls < 0; });
  EXPECT_EQ(polled, qrl::make_quasi_random_network(p, 0));
  EXPECT_GT(polled.angles().size(), 0u);
  EXPECT_GE(polls.load(), 5);
  for (int stop_at = 1; stop_at <= polls.load(); ++stop_at) {
    std::atomic<int> calls{0};
    EXPECT_THROW(qrl::make_quasi_random_network(p, 0, [&] { return ++calls >= stop_at; }), qrl::Interrupted)
        << "stop at poll " << stop_at;
  }
}

TEST(ConnectSprings, PerfectFccHas21BondsPerParticle) {
  for (int cells : {3, 4, 6}) {
    const double d = 1.3, c_L = 2.5;
    const auto p = lattice(cells, 0.0, 0.0, 1.7, d);
    const auto sites = qrl::quasi_random_sites(p, 0);
    const Network net = qrl::connect_springs(qrl::lattice_box(p), sites, rules(1.9 * d, 0, 0, c_L, d));
    const std::size_t n = sites.size();
    EXPECT_EQ(net.bonds().size(), 21 * n);
    EXPECT_TRUE(net.angles().empty());
    // Per particle: 12 bonds at d, 6 at √2·d, 24 at √3·d (1e-12: sites round at a few ulps of L).
    std::vector<std::array<int, 3>> shells(n, {0, 0, 0});
    for (const qrl::Bond& b : net.bonds()) {
      int shell = -1;
      for (int s = 0; s < 3; ++s)
        if (std::abs(b.rest_length - std::sqrt(s + 1.0) * d) < 1e-12) shell = s;
      ASSERT_GE(shell, 0) << "bond length " << b.rest_length;
      ++shells[b.i][shell];
      ++shells[b.j][shell];
      EXPECT_EQ(b.stiffness, c_L * d / b.rest_length);
    }
    for (const auto& s : shells) EXPECT_EQ(s, (std::array<int, 3>{12, 6, 24}));
  }
}

// Nearest-neighbour triangles of the perfect FCC: each site has 12 neighbours, each neighbour 4
// common neighbours with it, so 24 equilateral triangles per site, 8 per site in total, all angles
// π/3. N = 2 has only two cells per axis in the grid (each neighbour cell visited once).
TEST(ConnectSprings, PerfectFccNearestNeighbourTriangles) {
  for (int cells : {2, 3, 4}) {
    auto p = lattice(cells, 0.0);
    p.a_cut = 1.1;  // N = 2 is too small a box for the default 1.9
    p.L_min = 0.9;
    const auto sites = qrl::quasi_random_sites(p, 0);
    const Network net = qrl::connect_springs(qrl::lattice_box(p), sites, rules(1.1, 0.9, 0.5));
    EXPECT_EQ(net.bonds().size(), 6 * sites.size());
    ASSERT_EQ(net.angles().size(), 24 * sites.size());
    for (const qrl::AngleSpring& a : net.angles()) {
      EXPECT_NEAR(a.rest_angle, pi / 3, 1e-12);
      EXPECT_NEAR(a.stiffness, 0.5, 1e-12);
    }
  }
}

TEST(ConnectSprings, MatchesBruteForceOnQuasiRandomLattices) {
  struct Case {
    int cells;
    double kdev, cutoff, angle_min;
  };
  for (const Case& c : {Case{3, 0.67, 1.9, 1.7}, Case{3, 0.67, 1.9, 1.0}, Case{3, 0.9, 1.5, 0.5},
                        Case{4, 0.67, 1.9, 1.48}, Case{5, 0.3, 1.9, 1.2}, Case{5, 0.67, 1.2, 0.0}}) {
    for (int realization = 0; realization < 2; ++realization) {
      SCOPED_TRACE("N=" + std::to_string(c.cells) + " kdev=" + std::to_string(c.kdev) +
                   " cutoff=" + std::to_string(c.cutoff) + " angle_min=" + std::to_string(c.angle_min) +
                   " r=" + std::to_string(realization));
      const auto p = lattice(c.cells, c.kdev);
      const Eigen::Vector3d box = qrl::lattice_box(p);
      const auto sites = qrl::quasi_random_sites(p, realization);
      const SpringRules r = rules(c.cutoff, c.angle_min, -0.11, 1.0, 1.0);
      const Reference ref = brute_force(box, sites, r);
      EXPECT_FALSE(ref.triangles.empty());
      expect_matches_reference(qrl::connect_springs(box, sites, r), ref, r);
    }
  }
}

// At N = 3 the reading "all three minimum-image distances in the shell" accepts triples that do
// not close in the periodic lattice; the triangle rule must not. This pins that the small-box case
// above really exercises the difference.
TEST(ConnectSprings, SmallBoxTrianglesMustClose) {
  const auto p = lattice(3, 0.67);
  const Eigen::Vector3d box = qrl::lattice_box(p);
  const auto sites = qrl::quasi_random_sites(p, 0);
  const SpringRules r = rules(1.9, 1.0, 1.0);
  const Reference ref = brute_force(box, sites, r);
  std::set<Triple> closing;
  for (const auto& [t, multiplicity] : ref.triangles) {
    EXPECT_EQ(multiplicity, 1);
    closing.insert(t);
  }
  EXPECT_TRUE(std::includes(ref.minimum_image_triples.begin(), ref.minimum_image_triples.end(),
                            closing.begin(), closing.end()));
  EXPECT_GT(ref.minimum_image_triples.size(), closing.size());
  EXPECT_EQ(qrl::connect_springs(box, sites, r).angles().size(), 3 * closing.size());
}

// Arbitrary points: a non-cubic box, close pairs, points on the box faces and outside the box
// (the search must wrap them itself).
TEST(ConnectSprings, MatchesBruteForceOnArbitraryPoints) {
  const Eigen::Vector3d box(3.9, 5.0, 6.5);
  for (unsigned seed : {1u, 2u, 3u}) {
    auto x = uniform_points(box, 160, seed);
    x[0] = Eigen::Vector3d::Zero();
    x[1] = Eigen::Vector3d(std::nextafter(box[0], 0.0), 1.0, box[2] - 0.5);
    x[2] = Eigen::Vector3d(-0.3, 7.5, 13.2);
    x[3] = Eigen::Vector3d(box[0] + 0.2, -4.9, 0.1);
    for (double angle_min : {0.0, 1.0}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " angle_min " + std::to_string(angle_min));
      const SpringRules r = rules(1.9, angle_min, 2.0, 1.5, 1.1);
      expect_matches_reference(qrl::connect_springs(box, x, r), brute_force(box, x, r), r);
    }
  }
}

TEST(ConnectSprings, RefusesABoxSmallerThanTwiceTheCutoff) {
  const Eigen::Vector3d box(5.0, 3.7, 5.0);
  try {
    qrl::connect_springs(box, uniform_points(box, 10, 1), rules(1.9));
    FAIL() << "expected qrl::InvalidInput";
  } catch (const qrl::InvalidInput& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("3.7000000000000002"), std::string::npos) << message;  // the box side
    EXPECT_NE(message.find("2*cutoff = 3.7999999999999998"), std::string::npos) << message;
  }
  // Exactly 2·cutoff is allowed.
  EXPECT_NO_THROW(qrl::connect_springs(Eigen::Vector3d::Constant(3.8), uniform_points(box, 10, 1), rules(1.9)));
}

TEST(ConnectSprings, RefusesInvalidInput) {
  const Eigen::Vector3d box = Eigen::Vector3d::Constant(5.0);
  auto x = uniform_points(box, 10, 1);
  EXPECT_THROW(qrl::connect_springs(box, x, rules(0.0)), qrl::InvalidInput);
  EXPECT_THROW(qrl::connect_springs(box, x, rules(std::nan(""))), qrl::InvalidInput);
  EXPECT_THROW(qrl::connect_springs(box, x, rules(1.0, -0.5, 1.0)), qrl::InvalidInput);
  EXPECT_THROW(qrl::connect_springs(Eigen::Vector3d(5, 5, -5), x, rules(1.0)), qrl::InvalidInput);
  x[4].y() = INFINITY;
  EXPECT_THROW(qrl::connect_springs(box, x, rules(1.0)), qrl::InvalidInput);
}

TEST(ConnectSprings, NoAnglesWithoutAngularStiffnessOrShell) {
  const auto p = lattice(4, 0.67);
  const Eigen::Vector3d box = qrl::lattice_box(p);
  const auto sites = qrl::quasi_random_sites(p, 0);
  const std::size_t bonds = qrl::connect_springs(box, sites, rules(1.9)).bonds().size();
  for (const SpringRules& r : {rules(1.9, 1.0, 0.0), rules(1.9, 1.9, 1.0), rules(1.9, 2.5, 1.0)}) {
    const Network net = qrl::connect_springs(box, sites, r);
    EXPECT_TRUE(net.angles().empty());
    EXPECT_EQ(net.bonds().size(), bonds);
  }
}

TEST(ConnectSprings, KeepsPositionsAndBox) {
  const Eigen::Vector3d box(4.0, 4.5, 5.0);
  const auto x = uniform_points(box, 50, 9);
  const Network net = qrl::connect_springs(box, x, rules(1.5));
  EXPECT_EQ(net.box(), box);
  EXPECT_EQ(net.positions(), x);
  EXPECT_TRUE(qrl::connect_springs(box, {}, rules(1.5)).bonds().empty());
}

TEST(MakeQuasiRandomNetwork, IsSitesThenSprings) {
  qrl::QrlParameters p = lattice(4, 0.67, 0.0, 1.7, 1.2);
  p.c_phi0 = -0.11;
  p.L_min = 1.5;
  p.c_L = 3.0;
  p.seed = 11;
  const Network net = qrl::make_quasi_random_network(p, 2);
  EXPECT_EQ(net, qrl::connect_springs(qrl::lattice_box(p), qrl::quasi_random_sites(p, 2), qrl::spring_rules(p)));
  EXPECT_FALSE(net.angles().empty());
  // Stiffness scales in absolute units: c_phi0·c_L·d² per rad² times (min arm / d)².
  for (const qrl::AngleSpring& a : net.angles()) {
    EXPECT_LT(a.stiffness, 0.0);
    EXPECT_GT(a.stiffness, -0.11 * 3.0 * 1.2 * 1.2 * 1.9 * 1.9);
  }
  p.kdev = 1.0;
  EXPECT_THROW(qrl::make_quasi_random_network(p, 0), qrl::InvalidInput);
}

}  // namespace
