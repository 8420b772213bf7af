#include "mechanics/linear_response.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "mechanics/spring_terms.hpp"
#include "network/disjoint_sets.hpp"
#include "network/network_source.hpp"
#include "common/text.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// ∂q/∂e from the arm derivatives of a spring coordinate q: with D = Σ_arms (∂q/∂arm) ⊗ arm, the
// affine strain arm → (I + ε)·arm changes q by Σ_αβ D_αβ·ε_αβ. A shear e_4 = 2ε_23 sets
// ε_23 = ε_32 = e_4/2, so its entry is ½(D_23 + D_32); likewise e_5, e_6. (For a bond,
// D = r·n nᵀ.)
Vector6d strain_gradient(const Eigen::Matrix3d& d) {
  Vector6d g;
  g << d(0, 0), d(1, 1), d(2, 2), 0.5 * (d(1, 2) + d(2, 1)), 0.5 * (d(0, 2) + d(2, 0)),
      0.5 * (d(0, 1) + d(1, 0));
  return g;
}

// The gradients of an angle with respect to its particles (vertex, arm1, arm2): the vertex
// starts both arms, so it gets minus their sum.
struct AngleParticleGradients {
  int particle[3];
  Eigen::Vector3d g[3];
  Vector6d arms;  // ∂θ/∂(a, b), kept for the strain gradient
};

AngleParticleGradients angle_particle_gradients(const PeriodicAngle& spring,
                                                const Eigen::Vector3d& a,
                                                const Eigen::Vector3d& b) {
  AngleParticleGradients out{{spring.vertex, spring.arm1, spring.arm2}, {}, angle_gradient(a, b)};
  out.g[1] = out.arms.head<3>();
  out.g[2] = out.arms.tail<3>();
  out.g[0] = -(out.g[1] + out.g[2]);
  return out;
}

// Calls f(k, count, particle, gradient, strain) for spring s at the reference (bonds first, then
// angle springs): its stiffness, the `count` (2 or 3) particles it moves, ∂q/∂x of each and ∂q/∂ε
// — the one place the linear response takes its per-spring gradients from. box: diag(system.box).
template <class F>
inline void spring_gradient(const SpringSystem& system, const Eigen::Matrix3d& box, std::size_t s, F& f) {
  int particle[3];
  Eigen::Vector3d gradient[3];
  if (s < system.bonds.size()) {
    const PeriodicBond& bond = system.bonds[s];
    const Eigen::Vector3d a = arm(system.positions, box, bond.i, bond.j, bond.shift);
    const Eigen::Vector3d n = length_gradient(a);
    particle[0] = bond.i;
    particle[1] = bond.j;
    gradient[0] = -n;
    gradient[1] = n;
    f(bond.stiffness, 2, particle, gradient, strain_gradient(n * a.transpose()));
    return;
  }
  const PeriodicAngle& spring = system.angles[s - system.bonds.size()];
  const Eigen::Vector3d a = arm(system.positions, box, spring.vertex, spring.arm1, spring.shift1);
  const Eigen::Vector3d b = arm(system.positions, box, spring.vertex, spring.arm2, spring.shift2);
  const AngleParticleGradients g = angle_particle_gradients(spring, a, b);
  for (int p = 0; p < 3; ++p) {
    particle[p] = g.particle[p];
    gradient[p] = g.g[p];
  }
  f(spring.stiffness, 3, particle, gradient,
    strain_gradient(g.arms.head<3>() * a.transpose() + g.arms.tail<3>() * b.transpose()));
}

// The same for every spring, in order.
template <class F>
void for_each_spring_gradient(const SpringSystem& system, F f) {
  const Eigen::Matrix3d box = system.box.asDiagonal();
  const std::size_t springs = system.bonds.size() + system.angles.size();
  for (std::size_t s = 0; s < springs; ++s) spring_gradient(system, box, s, f);
}

// Springs in fixed chunks for the sums over springs that run on threads: each chunk's partial sum
// in spring order, the chunks' sums added in chunk order, so that the result does not depend on
// the thread count.
constexpr std::size_t kSpringChunk = 16384;

std::string describe(double value) { return significant(value, 15); }

// Block row of particle p with `fixed` removed (−1: none): p, or p − 1 after the fixed one.
inline int block_row(int p, int fixed) { return (fixed >= 0 && p > fixed) ? p - 1 : p; }

// Calls f(p, q, rank_one) for every pair of distinct particles a spring couples (a bond its two
// particles, an angle spring all three); rank_one: a bond of k ≥ 0, whose block alone is −k·n nᵀ
// with k = (√k)².
template <class F>
void for_each_coupling(const SpringSystem& system, F f) {
  for (const PeriodicBond& bond : system.bonds) f(bond.i, bond.j, bond.stiffness >= 0);
  for (const PeriodicAngle& spring : system.angles) {
    f(spring.vertex, spring.arm1, false);
    f(spring.vertex, spring.arm2, false);
    f(spring.arm1, spring.arm2, false);
  }
}

// The block pattern of H without the fixed particle: counting sort of the couplings by row, then
// each row sorted. A block that one bond of k ≥ 0 alone makes is a bond block (rank one); the
// diagonal and every block of several springs (two images of one pair, or any angle spring), or
// of a bond of negative stiffness, are general blocks. Linear in the springs.
BlockSparse3 empty_hessian(const SpringSystem& system, int fixed) {
  const int n = system.particles - (fixed >= 0 ? 1 : 0);
  std::vector<int> start(size_t(n) + 1, 0);
  for_each_coupling(system, [&](int p, int q, bool) {
    if (p == fixed || q == fixed) return;
    ++start[size_t(block_row(p, fixed)) + 1];
    ++start[size_t(block_row(q, fixed)) + 1];
  });
  for (int b = 0; b < n; ++b) start[size_t(b) + 1] += start[size_t(b)];
  // Each coupling as 2·column + (1 unless a rank-one bond's), so that sorting groups a column's.
  std::vector<int> coupled(size_t(start[size_t(n)]));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for_each_coupling(system, [&](int p, int q, bool rank_one) {
    if (p == fixed || q == fixed) return;
    const int a = block_row(p, fixed), b = block_row(q, fixed), tag = rank_one ? 0 : 1;
    coupled[size_t(fill[size_t(a)]++)] = 2 * b + tag;
    coupled[size_t(fill[size_t(b)]++)] = 2 * a + tag;
  });
  std::vector<int> row_start(size_t(n) + 1, 0), columns, bond_start(size_t(n) + 1, 0), bond_columns;
  columns.reserve(size_t(n));
  for (int b = 0; b < n; ++b) {
    const auto first = coupled.begin() + start[size_t(b)];
    const auto last = coupled.begin() + start[size_t(b) + 1];
    std::sort(first, last);
    bool diagonal = false;
    for (auto it = first; it != last;) {
      const int column = *it / 2;
      auto next = it;
      while (next != last && *next / 2 == column) ++next;
      if (!diagonal && column > b) columns.push_back(b), diagonal = true;
      if (next - it == 1 && *it % 2 == 0)
        bond_columns.push_back(column);
      else
        columns.push_back(column);
      it = next;
    }
    if (!diagonal) columns.push_back(b);
    row_start[size_t(b) + 1] = static_cast<int>(columns.size());
    bond_start[size_t(b) + 1] = static_cast<int>(bond_columns.size());
  }
  std::vector<int>().swap(coupled);
  columns.shrink_to_fit();
  bond_columns.shrink_to_fit();
  return BlockSparse3(std::move(row_start), std::move(columns), std::move(bond_start), std::move(bond_columns));
}

// The springs at each particle, bonds first (their index s), then angle springs (bonds + their
// index), each ascending: the order in which the springs' terms are summed into H.
struct Incidence {
  std::vector<int> start;  // particles + 1
  std::vector<int> spring;
};

Incidence incidence(const SpringSystem& system) {
  Incidence in;
  in.start.assign(size_t(system.particles) + 1, 0);
  for (const PeriodicBond& bond : system.bonds) ++in.start[size_t(bond.i) + 1], ++in.start[size_t(bond.j) + 1];
  for (const PeriodicAngle& a : system.angles)
    ++in.start[size_t(a.vertex) + 1], ++in.start[size_t(a.arm1) + 1], ++in.start[size_t(a.arm2) + 1];
  for (int p = 0; p < system.particles; ++p) in.start[size_t(p) + 1] += in.start[size_t(p)];
  in.spring.resize(size_t(in.start[size_t(system.particles)]));
  std::vector<int> fill(in.start.begin(), in.start.end() - 1);
  const int bonds = static_cast<int>(system.bonds.size());
  for (int s = 0; s < bonds; ++s) {
    const PeriodicBond& bond = system.bonds[size_t(s)];
    in.spring[size_t(fill[size_t(bond.i)]++)] = s;
    in.spring[size_t(fill[size_t(bond.j)]++)] = s;
  }
  for (int s = 0; s < static_cast<int>(system.angles.size()); ++s) {
    const PeriodicAngle& a = system.angles[size_t(s)];
    for (const int p : {a.vertex, a.arm1, a.arm2}) in.spring[size_t(fill[size_t(p)]++)] = bonds + s;
  }
  return in;
}

}  // namespace

std::vector<SpringGradient> spring_gradients(const SpringSystem& system) {
  std::vector<SpringGradient> out;
  out.reserve(system.bonds.size() + system.angles.size());
  for_each_spring_gradient(system, [&out](double k, int count, const int* particle,
                                          const Eigen::Vector3d* gradient, const Vector6d& strain) {
    SpringGradient s;
    s.stiffness = k, s.count = count, s.strain = strain;
    for (int p = 0; p < count; ++p) s.particle[p] = particle[p], s.gradient[p] = gradient[p];
    out.push_back(s);
  });
  return out;
}

StrainResponse assemble_strain_response(const SpringSystem& system) {
  // One pass on one thread: gathering Ξ by particle on threads, as H is, computes each spring's
  // gradients two or three times and was slower at N = 20 on two threads (0.044 s against 0.033).
  StrainResponse response;
  response.xi.setZero(3 * system.particles, 6);
  // B accumulates in its lower triangle and is mirrored at the end, so it is exactly symmetric
  // ((k·s)·sᵀ would round its two triangles differently).
  auto born = response.born.selfadjointView<Eigen::Lower>();  // a view: updates response.born
  for_each_spring_gradient(system, [&](double k, int count, const int* particle,
                                       const Eigen::Vector3d* gradient, const Vector6d& strain) {
    for (int p = 0; p < count; ++p)
      response.xi.middleRows<3>(3 * particle[p]) += k * gradient[p] * strain.transpose();
    born.rankUpdate(strain, k);
  });
  response.born.triangularView<Eigen::StrictlyUpper>() = response.born.transpose();
  return response;
}

BlockSparse3 assemble_hessian_blocks(const SpringSystem& system, int fixed) {
  // Gathered by block row: row b sums the terms of the springs at its particle in the springs'
  // order, the order in which a pass over the springs would add them, so each block is the same
  // sum in the same order on any thread count, and rows go to threads without any two writing one
  // block. Each spring's gradients are computed again for each particle it moves (two or three
  // times): cheap beside what the threads save.
  if (system.bonds.size() + system.angles.size() > size_t(std::numeric_limits<int>::max() / 3))
    throw InvalidInput("the network has too many springs for 32-bit indices; use a smaller network");
  BlockSparse3 H = empty_hessian(system, fixed);
  const Incidence in = incidence(system);
  const Eigen::Matrix3d box = system.box.asDiagonal();
  const int rows = static_cast<int>(H.rows() / 3);
  const int bonds = static_cast<int>(system.bonds.size());
#pragma omp parallel for schedule(dynamic, 256) if (rows > 8192)
  for (int b = 0; b < rows; ++b) {
    const int particle = (fixed >= 0 && b >= fixed) ? b + 1 : b;
    for (int e = in.start[size_t(particle)]; e < in.start[size_t(particle) + 1]; ++e) {
      const int s = in.spring[size_t(e)];
      if (s < bonds) {
        // ∂r/∂x_i = −n, ∂r/∂x_j = n: blocks k·n nᵀ on the diagonal, −k·n nᵀ off it.
        const PeriodicBond& bond = system.bonds[size_t(s)];
        const Eigen::Vector3d n = length_gradient(arm(system.positions, box, bond.i, bond.j, bond.shift));
        const Eigen::Matrix3d K = bond.stiffness * n * n.transpose();
        H.add(b, b, K);
        const int other = bond.i == particle ? bond.j : bond.i;
        if (other != fixed) H.add_bond(b, block_row(other, fixed), bond.stiffness, n);
        continue;
      }
      const PeriodicAngle& spring = system.angles[size_t(s - bonds)];
      const Eigen::Vector3d a = arm(system.positions, box, spring.vertex, spring.arm1, spring.shift1);
      const Eigen::Vector3d c = arm(system.positions, box, spring.vertex, spring.arm2, spring.shift2);
      const AngleParticleGradients g = angle_particle_gradients(spring, a, c);
      const int self = g.particle[0] == particle ? 0 : g.particle[1] == particle ? 1 : 2;
      for (int q = 0; q < 3; ++q)
        if (g.particle[q] != fixed)
          H.add(b, block_row(g.particle[q], fixed), spring.stiffness * g.g[self] * g.g[q].transpose());
    }
  }
  return H;
}

Eigen::SparseMatrix<double> assemble_hessian_upper(const SpringSystem& system) {
  return assemble_hessian_blocks(system, -1).upper();
}

namespace {

// relaxed_stiffness with the strain count M fixed at compile time where it is 6 or 3 (the sums
// over millions of springs are then free of dynamic-size arithmetic).
template <int M>
RelaxedStiffness relaxed_stiffness_of(const SpringSystem& system, const Eigen::Matrix<double, 6, Eigen::Dynamic>& S_in,
                                      const MultiVector& U, int fixed) {
  const Eigen::Index m = S_in.cols();
  const Eigen::Matrix<double, 6, M> S = S_in;
  struct Sums {
    Eigen::Matrix<double, M, M> solved;
    Eigen::Matrix<double, 6, M> mixed;
    Eigen::Matrix<double, 1, M> magnitude, energy;
  };
  const std::size_t springs = system.bonds.size() + system.angles.size();
  const long chunks = static_cast<long>((springs + kSpringChunk - 1) / kSpringChunk);
  std::vector<Sums> partial(size_t(std::max(chunks, 1L)));
  const Eigen::Matrix3d box = system.box.asDiagonal();
#pragma omp parallel for schedule(dynamic, 1) if (chunks > 4)
  for (long c = 0; c < chunks; ++c) {
    Sums& sum = partial[size_t(c)];
    sum.solved.setZero(m, m);
    sum.mixed.setZero(6, m);
    sum.magnitude.setZero(1, m);
    sum.energy.setZero(1, m);
    Eigen::Matrix<double, 3, M> u(3, m);
    Eigen::Matrix<double, 1, M> delta(1, m), size(1, m);  // δ per column, and the magnitudes it is summed from
    // Particle p's rows of U (zero for the fixed particle).
    auto displacement = [&](int p) {
      if (p == fixed) {
        u.setZero(3, m);
        return;
      }
      u = U.middleRows(3 * static_cast<Eigen::Index>((fixed >= 0 && p > fixed) ? p - 1 : p), 3);
    };
    auto add = [&](double k, int count, const int* particle, const Eigen::Vector3d* gradient, const Vector6d& strain) {
      delta.noalias() = strain.transpose() * S;
      size = delta.cwiseAbs();
      for (int p = 0; p < count; ++p) {
        displacement(particle[p]);
        delta.noalias() -= gradient[p].transpose() * u;
        size += gradient[p].cwiseAbs().transpose() * u.cwiseAbs();
      }
      sum.solved.noalias() += k * delta.transpose() * delta;
      sum.mixed.noalias() += k * strain * delta;
      sum.magnitude += std::abs(k) * delta.cwiseAbs().cwiseProduct(size);
      sum.energy += std::abs(k) * delta.cwiseAbs2();
    };
    const std::size_t last = std::min(springs, size_t(c + 1) * kSpringChunk);
    for (std::size_t s = size_t(c) * kSpringChunk; s < last; ++s) spring_gradient(system, box, s, add);
  }
  RelaxedStiffness out;
  out.solved.setZero(m, m);
  out.mixed.setZero(6, m);
  Eigen::VectorXd magnitude_sum = Eigen::VectorXd::Zero(m), energy_sum = Eigen::VectorXd::Zero(m);
  for (long c = 0; c < chunks; ++c) {
    const Sums& sum = partial[size_t(c)];
    out.solved += sum.solved;
    out.mixed += sum.mixed;
    magnitude_sum += sum.magnitude.transpose();
    energy_sum += sum.energy.transpose();
  }
  constexpr double eps = std::numeric_limits<double>::epsilon();
  out.rounding = 4.0 * eps * magnitude_sum + eps * std::sqrt(std::max(static_cast<double>(springs), 1.0)) * energy_sum;
  // Exactly symmetric (the rank-one updates round both triangles alike, but say so explicitly).
  out.solved = 0.5 * (out.solved + out.solved.transpose()).eval();
  return out;
}

}  // namespace

RelaxedStiffness relaxed_stiffness(const SpringSystem& system, const Eigen::Matrix<double, 6, Eigen::Dynamic>& S,
                                   const MultiVector& U, int fixed) {
  if (S.cols() == 6) return relaxed_stiffness_of<6>(system, S, U, fixed);
  if (S.cols() == 3) return relaxed_stiffness_of<3>(system, S, U, fixed);
  return relaxed_stiffness_of<Eigen::Dynamic>(system, S, U, fixed);
}

namespace {

// Calls f(w) with each spring's Hessian weight w = |k|·Σ_p‖∂q/∂x_p‖², in the springs' order.
template <class F>
void for_each_hessian_weight(const SpringSystem& system, F f) {
  for_each_spring_gradient(system, [&](double k, int count, const int*, const Eigen::Vector3d* g, const Vector6d&) {
    double trace = 0.0;
    for (int p = 0; p < count; ++p) trace += g[p].squaredNorm();
    f(std::abs(k) * trace);
  });
}

}  // namespace

std::vector<double> spring_hessian_weights(const SpringSystem& system) {
  std::vector<double> weight;
  weight.reserve(system.bonds.size() + system.angles.size());
  for_each_hessian_weight(system, [&](double w) { weight.push_back(w); });
  return weight;
}

double hessian_trace(const SpringSystem& system) {
  // Summed as the weights come, without the vector of them (N = 60: 137 MB).
  double trace = 0.0;
  for_each_hessian_weight(system, [&](double w) { trace += w; });
  return trace;
}

std::vector<std::vector<int>> strongly_coupled_particles(const SpringSystem& system, double contrast) {
  const std::vector<double> weight = spring_hessian_weights(system);
  if (weight.empty()) return {};
  std::vector<double> sorted = weight;
  auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  const double threshold = contrast * *middle;
  DisjointSets joined(system.particles);
  bool any = false;
  size_t s = 0;
  for_each_spring_gradient(system, [&](double, int count, const int* particle, const Eigen::Vector3d*,
                                       const Vector6d&) {
    if (weight[s++] > threshold) {
      any = true;
      for (int p = 1; p < count; ++p) joined.join(particle[0], particle[p]);
    }
  });
  return any ? joined.sets(2) : std::vector<std::vector<int>>{};
}

void require_stress_free(const SpringSystem& system, double tolerance) {
  const Eigen::Matrix3d box = system.box.asDiagonal();
  const std::string why = "; qrl computes the stiffness of a stress-free reference";
  for (std::size_t s = 0; s < system.bonds.size(); ++s) {
    const PeriodicBond& bond = system.bonds[s];
    const double r = length(arm(system.positions, box, bond.i, bond.j, bond.shift));
    // Written so that a NaN length fails too.
    if (!(std::abs(r - bond.rest_length) <= tolerance * bond.rest_length))
      throw NetworkItemError("bond", s, "bond " + std::to_string(s) + " (" + std::to_string(bond.i) + "-" +
                         std::to_string(bond.j) + ") is not at rest: length " + describe(r) +
                         " vs rest length " + describe(bond.rest_length) + " (relative tolerance " +
                         describe(tolerance) + ")" + why);
  }
  for (std::size_t s = 0; s < system.angles.size(); ++s) {
    const PeriodicAngle& spring = system.angles[s];
    const double theta =
        angle(arm(system.positions, box, spring.vertex, spring.arm1, spring.shift1),
              arm(system.positions, box, spring.vertex, spring.arm2, spring.shift2));
    if (!(std::abs(theta - spring.rest_angle) <= tolerance))
      throw NetworkItemError("angle", s, "angle spring " + std::to_string(s) + " (vertex " +
                         std::to_string(spring.vertex) + ", arms " + std::to_string(spring.arm1) +
                         " and " + std::to_string(spring.arm2) + ") is not at rest: angle " +
                         describe(theta) + " rad vs rest angle " + describe(spring.rest_angle) +
                         " rad (absolute tolerance " + describe(tolerance) + " rad)" + why);
  }
}

}  // namespace qrl::internal
