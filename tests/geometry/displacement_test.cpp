// The per-site displacement sampler and the random stream (conventions §2).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "geometry/displacement.hpp"

namespace {

using qrl::internal::realization_seed;
using qrl::internal::sample_displacement;
using qrl::internal::uniform01;

constexpr double pi = 3.14159265358979323846;

// The allowed set of conventions §2, written from its definition (12 dodecahedron faces, sphere, cube),
// not from the pyramid construction the sampler uses. `tolerance` loosens every condition.
bool in_allowed_set(const Eigen::Vector3d& u, double kdev, double d, double tolerance) {
  const double a = d / std::sqrt(2.0);
  for (int p = 0; p < 3; ++p)
    for (int q = p + 1; q < 3; ++q)
      for (double sign : {1.0, -1.0})
        if (std::abs(u[p] + sign * u[q]) / std::sqrt(2.0) > 0.5 * kdev * d + tolerance) return false;
  if (u.norm() <= 0.5 * kdev * d - tolerance) return false;
  if (u.cwiseAbs().maxCoeff() <= 0.5 * kdev * a - tolerance) return false;
  return true;
}

// Which of the six pyramid tips holds u: 2·axis + (negative ? 1 : 0).
int direction(const Eigen::Vector3d& u) {
  int axis = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(u[c]) > std::abs(u[axis])) axis = c;
  return 2 * axis + (u[axis] < 0 ? 1 : 0);
}

TEST(Uniform01, IsTheTop53BitsOfTheRawOutput) {
  std::mt19937_64 engine(42), raw(42);
  for (int n = 0; n < 1000; ++n) {
    const double u = uniform01(engine);
    EXPECT_EQ(u, std::ldexp(static_cast<double>(raw() >> 11), -53));
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

// The derivation is part of the reproducibility contract: pin its values so that a change shows.
TEST(RealizationSeed, IsPinnedAndDistinctPerRealization) {
  EXPECT_EQ(realization_seed(1, 0), 6791897765849424158ULL);
  EXPECT_EQ(realization_seed(1, 1), 9716232063330790915ULL);
  std::set<std::uint64_t> seeds;
  for (std::uint64_t seed : {0ULL, 1ULL, 2ULL, 0xffffffffffffffffULL})
    for (std::uint64_t r = 0; r < 1000; ++r) seeds.insert(realization_seed(seed, r));
  EXPECT_EQ(seeds.size(), 4000u);
}

// Every sample satisfies the three conditions exactly as computed (no tolerance for the strict
// sphere condition: the sampler accepts on the same squared norm), and the face and cube
// conditions up to 1e-15·d, a few ulps of the coordinates (≤ d), which the scaling can round by.
TEST(SampleDisplacement, StaysInTheAllowedSet) {
  for (double kdev : {1e-6, 0.2, 0.67, 0.999}) {
    const double d = 1.3;
    std::mt19937_64 engine(7);
    for (int n = 0; n < 20000; ++n) {
      const Eigen::Vector3d u = sample_displacement(kdev, d, engine);
      EXPECT_GT(u.squaredNorm(), 0.25 * kdev * kdev * d * d);
      EXPECT_LE(u.norm(), kdev * d / std::sqrt(2.0) * (1 + 1e-15));
      ASSERT_TRUE(in_allowed_set(u, kdev, d, 1e-15 * d))
          << "kdev " << kdev << " u = " << u.transpose();
    }
  }
}

// χ² test of the six directions, 5 degrees of freedom; 20.515 is the 0.1% critical value. The
// seed is fixed, so this passes or fails deterministically; with a correct sampler a random seed
// would fail once in a thousand.
TEST(SampleDisplacement, SixDirectionsAreEquallyLikely) {
  const int samples = 60000;
  std::mt19937_64 engine(2018);
  std::array<int, 6> count{};
  for (int n = 0; n < samples; ++n) ++count[direction(sample_displacement(0.67, 1.0, engine))];
  double chi2 = 0;
  const double expected = samples / 6.0;
  for (int c : count) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 20.515) << count[0] << " " << count[1] << " " << count[2] << " " << count[3]
                          << " " << count[4] << " " << count[5];
}

// Uniformity inside the region: the fraction of samples with |u| < ρ against an independent Monte
// Carlo estimate of the volume fraction (rejection from the bounding cube with the definition of
// the set). Tolerance 4.5 binomial standard errors of the difference, for each of six radii.
TEST(SampleDisplacement, RadialDistributionIsUniformInTheRegion) {
  const double kdev = 0.67, d = 1.0;
  const double r_min = 0.5 * kdev * d, r_max = kdev * d / std::sqrt(2.0);
  const std::vector<double> radii = {0.05, 0.15, 0.3, 0.5, 0.7, 0.9};

  const int samples = 200000;
  std::vector<int> below(radii.size(), 0);
  std::mt19937_64 engine(99);
  for (int n = 0; n < samples; ++n) {
    const double r = sample_displacement(kdev, d, engine).norm();
    for (std::size_t k = 0; k < radii.size(); ++k) below[k] += r < r_min + radii[k] * (r_max - r_min);
  }

  // The reference: uniform points in the cube [−r_max, r_max]³ (it holds the dodecahedron).
  std::mt19937_64 reference_engine(12345);
  std::vector<int> reference_below(radii.size(), 0);
  int accepted = 0, proposed = 0;
  while (accepted < samples) {
    Eigen::Vector3d u;
    for (int c = 0; c < 3; ++c) u[c] = r_max * (2 * uniform01(reference_engine) - 1);
    ++proposed;
    if (!in_allowed_set(u, kdev, d, 0.0)) continue;
    ++accepted;
    for (std::size_t k = 0; k < radii.size(); ++k)
      reference_below[k] += u.norm() < r_min + radii[k] * (r_max - r_min);
  }

  // The reference itself: its acceptance must match the analytic volume of the set, six pyramids
  // (4/3)s³ less six sphere caps π(4√2 − 5)s³/3 with s = kdev·a/2 = r_max/2, in the cube (2·r_max)³.
  const double s = 0.5 * r_max;
  const double volume = 6 * (4.0 / 3.0 - pi * (4 * std::sqrt(2.0) - 5) / 3.0) * s * s * s;
  const double p_accept = volume / std::pow(2 * r_max, 3);
  EXPECT_NEAR(static_cast<double>(accepted) / proposed, p_accept,
              4.5 * std::sqrt(p_accept * (1 - p_accept) / proposed));

  for (std::size_t k = 0; k < radii.size(); ++k) {
    const double p1 = static_cast<double>(below[k]) / samples;
    const double p2 = static_cast<double>(reference_below[k]) / samples;
    const double p = 0.5 * (p1 + p2);
    EXPECT_NEAR(p1, p2, 4.5 * std::sqrt(p * (1 - p) * 2.0 / samples)) << "radius fraction " << radii[k];
  }
}

// A tiny kdev (issue 25: from ~1e-170 on every proposal was rejected, |u|² and the sphere's radius²
// both underflowing to 0, and the sampler never returned). The sampler works at the mantissa of
// kdev·d, so halving kdev halves u exactly: kdev = 2^-k·0.5 draws 2^-k times the bits of kdev =
// 0.5 from the same engine state, down to where u itself leaves the normal doubles (2^-800·d ≈
// 1.5e-241·d, normal), and it still returns (in the allowed set, scaled back) at a subnormal kdev.
TEST(SampleDisplacement, TinyKdevIsTheScaledSampleOfItsMantissa) {
  const double d = 1.3;
  for (int k : {1, 100, 560, 800}) {
    std::mt19937_64 tiny_engine(11), reference_engine(11);
    for (int n = 0; n < 2000; ++n) {
      const Eigen::Vector3d u = sample_displacement(std::ldexp(0.5, -k), d, tiny_engine);
      const Eigen::Vector3d reference = sample_displacement(0.5, d, reference_engine);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(std::ldexp(u[c], k), reference[c]) << "k " << k;
    }
  }
  std::mt19937_64 engine(3);
  const double smallest_kdev = std::numeric_limits<double>::denorm_min();
  for (int n = 0; n < 1000; ++n)
    EXPECT_LE(sample_displacement(smallest_kdev, d, engine).cwiseAbs().maxCoeff(), smallest_kdev);
}

// The sampler only moves the engine: the same engine state gives the same displacement bits.
TEST(SampleDisplacement, IsAFunctionOfTheEngineState) {
  std::mt19937_64 a(5), b(5);
  for (int n = 0; n < 1000; ++n) EXPECT_EQ(sample_displacement(0.5, 2.0, a), sample_displacement(0.5, 2.0, b));
}

}  // namespace
