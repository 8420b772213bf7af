#include "geometry/displacement.hpp"

#include <cmath>
#include <string>

#include "common/interrupt.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice_parameters.hpp"

namespace qrl {

namespace internal {

namespace {

std::uint64_t splitmix64_mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

std::uint64_t realization_seed(std::uint64_t seed, std::uint64_t realization) {
  return splitmix64_mix(splitmix64_mix(seed) + realization);
}

// The scaled dodecahedron is the cube |u_c| ≤ s (s = kdev·a/2) plus six square pyramids, one on
// each cube face, with apexes at 2s = kdev·a on the axes; the allowed set is those pyramids minus
// the inscribed sphere (radius kdev·d/2 = √2·s, which pokes out through every cube face and is
// tangent to the dodecahedron's faces). We sample the pyramids uniformly and reject points inside
// the sphere, accepting 1 − π(4√2 − 5)/4 ≈ 48% of proposals.
//
// Sampling the pyramids without picking one first: the cube [−1, 1]³ is the union of six pyramids
// with apex at its centre, one per face, and the largest |v_c| of a uniform point v tells which one
// holds it, uniformly within it. Reflecting that pyramid along its axis, t = s·(2 − |v_c|), and
// scaling the other coordinates by s maps it affinely (so uniformly) onto the pyramid tip on the
// same face. This costs three uniforms per proposal and no transcendental functions, whose last bit
// could differ between math libraries.
//
// Scale: kdev·d is split as m·2^e (m in [1/4, 1), from frexp of each factor), the proposal drawn
// and tested at the length m and only the accepted u multiplied by 2^e. Powers of two commute with
// rounding, so wherever kdev·d and |u|² are normal doubles this draws the same bits as sampling at
// kdev·d itself. For a tiny kdev·d (below ~1e-154) the squares there underflow, and from ~1e-162
// on both sides of the sphere test are 0 and every proposal was rejected; at m nothing underflows.
Eigen::Vector3d sample_displacement(double kdev, double d, std::mt19937_64& engine) {
  int kdev_exponent = 0, d_exponent = 0;
  const double mantissa = std::frexp(kdev, &kdev_exponent) * std::frexp(d, &d_exponent);
  const int exponent = kdev_exponent + d_exponent;
  const double s = 0.5 * mantissa / std::sqrt(2.0);
  const double sphere_radius = 0.5 * mantissa;
  const double sphere_radius2 = sphere_radius * sphere_radius;
  // A proposal is accepted with probability 0.48 whatever kdev, so 2000 rejections in a row have
  // probability 0.52^2000 < 1e-568: the bound is never reached, it only makes the loop finite.
  constexpr int kMaxProposals = 2000;
  for (int proposal = 0; proposal < kMaxProposals; ++proposal) {
    Eigen::Vector3d v;
    for (int c = 0; c < 3; ++c) v[c] = 2.0 * uniform01(engine) - 1.0;
    int axis = 0;
    for (int c = 1; c < 3; ++c)
      if (std::abs(v[c]) > std::abs(v[axis])) axis = c;
    Eigen::Vector3d u = s * v;
    const double t = s * (2.0 - std::abs(v[axis]));
    u[axis] = v[axis] < 0.0 ? -t : t;
    if (u.squaredNorm() > sphere_radius2) {
      for (int c = 0; c < 3; ++c) u[c] = std::ldexp(u[c], exponent);
      return u;
    }
  }
  throw Error("displacement sampler: " + std::to_string(kMaxProposals) +
              " proposals rejected in a row (probability below 1e-568; the random stream is broken)");
}

}  // namespace internal

std::vector<Eigen::Vector3d> quasi_random_sites(const QrlParameters& parameters, int realization,
                                                const InterruptCheck& interrupt) {
  validate(parameters);
  if (realization < 0)
    throw InvalidInput("realization = " + std::to_string(realization) +
                       " is out of range: allowed is an integer >= 0");
  std::vector<Eigen::Vector3d> sites = internal::fcc_sites(parameters.cells, parameters.d);
  // k_dev = 0 is the perfect lattice itself: no draws, no rounding from adding a zero displacement.
  if (parameters.kdev == 0.0) return sites;

  const Eigen::Vector3d box = lattice_box(parameters);
  std::mt19937_64 engine(internal::realization_seed(parameters.seed, static_cast<std::uint64_t>(realization)));
  constexpr std::size_t kPollInterval = 65536;  // sites: a few milliseconds
  for (std::size_t site = 0; site < sites.size(); ++site) {
    if (site % kPollInterval == 0) internal::throw_if_interrupted(interrupt, "quasi_random_sites");
    Eigen::Vector3d& x = sites[site];
    x += internal::sample_displacement(parameters.kdev, parameters.d, engine);
    // |u| < a, so one period at most. A tiny negative x + L can round to L itself, hence the
    // second test after the first (x − L is exact there).
    for (int c = 0; c < 3; ++c) {
      if (x[c] < 0.0) x[c] += box[c];
      if (x[c] >= box[c]) x[c] -= box[c];
    }
  }
  return sites;
}

}  // namespace qrl
