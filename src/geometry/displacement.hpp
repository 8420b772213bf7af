#pragma once
// The parts of qrl::quasi_random_sites (conventions §2), exposed so that tests can check each on
// its own: the perfect FCC sites in their fixed order, the random stream of one realization, and
// the per-site displacement sampler.
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

namespace qrl::internal {

// The perfect FCC sites a·(n, m, k), a = d/√2, n + m + k even, of a box of `cells` cubic cells
// (side 2a) per axis: 4·cells³ sites with coordinates in [0, cells·2a). Order: cell by cell, cell
// (cx, cy, cz) at position (cz·cells + cy)·cells + cx (x fastest, z slowest); inside a cell, site
// b = 0..3 at 2a·(cx, cy, cz) + a·{(0,0,0), (1,1,0), (1,0,1), (0,1,1)}[b]. So site 4·cell + b.
std::vector<Eigen::Vector3d> fcc_sites(int cells, double d);

// The seed of realization r's std::mt19937_64: mix(mix(seed) + r), with mix the splitmix64 output
// function (x += 0x9e3779b97f4a7c15, then its two xor-shift-multiply rounds and a final
// xor-shift). mix is a bijection of 64-bit integers, so for one seed every realization gets its
// own stream; each stream depends on (seed, r) only, never on which realizations ran before.
std::uint64_t realization_seed(std::uint64_t seed, std::uint64_t realization);

// A uniform double in [0, 1) from one raw 64-bit output: (x >> 11)·2^-53. Only the engine's raw
// output (fixed by the C++ standard) is used, never a std:: distribution, whose algorithms differ
// between standard libraries.
inline double uniform01(std::mt19937_64& engine) {
  constexpr double two_to_minus_53 = 1.0 / 9007199254740992.0;
  return static_cast<double>(engine() >> 11) * two_to_minus_53;
}

// One displacement u, uniform over the allowed set of conventions §2 for 0 < kdev < 1: inside the
// rhombic dodecahedron scaled by kdev, outside its inscribed sphere (|u| > kdev·d/2) and outside
// the cube max|u_c| ≤ kdev·a/2. Then kdev·d/2 < |u| ≤ kdev·d/√2.
Eigen::Vector3d sample_displacement(double kdev, double d, std::mt19937_64& engine);

}  // namespace qrl::internal
