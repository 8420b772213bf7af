#pragma once
// A network that is not a quasi-random lattice, built in code through qrl's public API: a simple
// cubic lattice (spacing a = 1, n×n×n sites in a periodic box of side n) with nearest-neighbour
// bonds (k1, along the axes) and next-nearest bonds (k2, along the face diagonals), every site
// displaced by a deterministic pseudo-random vector of amplitude ≤ `perturbation`. Rest lengths are
// the displaced distances (the network is at rest); stiffnesses do not depend on them.
//
// Unperturbed, every site is an inversion centre, so C is the Born term:
//   C11 = k1 + 2·k2, C12 = C44 = k2 (per unit length, a = 1).
// Shared by the consumer (main.cpp) and the test that builds it, so both solve the same network.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "qrl/network.hpp"

namespace consumer {

struct CubicParameters {
  int n = 4;                  // sites per side (≥ 3: the diagonal bond √2 must be < n/2)
  double perturbation = 0.05;  // largest displacement per component, in units of a
  double k1 = 1.0, k2 = 0.5;
  std::uint64_t seed = 12345;
};

// A small 64-bit generator (splitmix64) that is the same everywhere; uniform in [-1, 1).
inline double next_uniform(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return 2.0 * static_cast<double>(z >> 11) * 0x1.0p-53 - 1.0;
}

inline qrl::Network perturbed_cubic(const CubicParameters& p) {
  const double L = p.n;
  qrl::Network network(Eigen::Vector3d(L, L, L));
  std::uint64_t state = p.seed;
  const auto index = [&](int x, int y, int z) {
    const auto wrap = [&](int v) { return ((v % p.n) + p.n) % p.n; };
    return (wrap(x) * p.n + wrap(y)) * p.n + wrap(z);
  };
  for (int x = 0; x < p.n; ++x)
    for (int y = 0; y < p.n; ++y)
      for (int z = 0; z < p.n; ++z) {
        Eigen::Vector3d r(x + 0.5, y + 0.5, z + 0.5);
        for (int c = 0; c < 3; ++c) r[c] += p.perturbation * next_uniform(state);
        network.add_particle(r);
      }
  // Each bond once: the three axis neighbours (+x, +y, +z) and the six face diagonals
  // (+x±y, +y±z, +z±x) of every site.
  static const int nearest[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  static const int diagonal[6][3] = {{1, 1, 0}, {1, -1, 0}, {0, 1, 1}, {0, 1, -1}, {1, 0, 1}, {-1, 0, 1}};
  const auto bond = [&](int i, int j, double k) {
    const Eigen::Vector3d arm = network.minimum_image(network.positions()[j] - network.positions()[i]);
    network.add_bond(i, j, arm.norm(), k);
  };
  for (int x = 0; x < p.n; ++x)
    for (int y = 0; y < p.n; ++y)
      for (int z = 0; z < p.n; ++z) {
        const int i = index(x, y, z);
        for (const auto& d : nearest) bond(i, index(x + d[0], y + d[1], z + d[2]), p.k1);
        for (const auto& d : diagonal) bond(i, index(x + d[0], y + d[1], z + d[2]), p.k2);
      }
  return network;
}

}  // namespace consumer
