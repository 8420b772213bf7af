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

// Calls f(k, count, particle, gradient, strain) for every spring at the reference: its
// stiffness, the `count` (2 or 3) particles it moves, ∂q/∂x of each and ∂q/∂ε — the one place
// the linear response takes its per-spring gradients from.
template <class F>
void for_each_spring_gradient(const SpringSystem& system, F f) {
  const Eigen::Matrix3d box = system.box.asDiagonal();
  int particle[3];
  Eigen::Vector3d gradient[3];
  for (const PeriodicBond& bond : system.bonds) {
    const Eigen::Vector3d a = arm(system.positions, box, bond.i, bond.j, bond.shift);
    const Eigen::Vector3d n = length_gradient(a);
    particle[0] = bond.i;
    particle[1] = bond.j;
    gradient[0] = -n;
    gradient[1] = n;
    f(bond.stiffness, 2, particle, gradient, strain_gradient(n * a.transpose()));
  }
  for (const PeriodicAngle& spring : system.angles) {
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
}

std::string describe(double value) { return significant(value, 15); }

// Calls f(p, q) for every pair of distinct particles a spring couples (a bond its two particles,
// an angle spring all three).
template <class F>
void for_each_coupled_pair(const SpringSystem& system, F f) {
  for (const PeriodicBond& bond : system.bonds) f(bond.i, bond.j);
  for (const PeriodicAngle& spring : system.angles) {
    f(spring.vertex, spring.arm1);
    f(spring.vertex, spring.arm2);
    f(spring.arm1, spring.arm2);
  }
}

// The block pattern of H without the fixed particle: counting sort of the coupled pairs by row,
// then each row sorted and deduplicated (most angle pairs repeat a bond). Linear in the springs.
BlockSparse3 empty_hessian(const SpringSystem& system, int fixed) {
  const int n = system.particles - (fixed >= 0 ? 1 : 0);
  auto row = [fixed](int p) { return (fixed >= 0 && p > fixed) ? p - 1 : p; };
  std::vector<int> start(size_t(n) + 1, 0);
  for (int b = 0; b < n; ++b) start[size_t(b) + 1] = 1;  // the diagonal
  for_each_coupled_pair(system, [&](int p, int q) {
    if (p == fixed || q == fixed) return;
    ++start[size_t(row(p)) + 1];
    ++start[size_t(row(q)) + 1];
  });
  for (int b = 0; b < n; ++b) start[size_t(b) + 1] += start[size_t(b)];
  std::vector<int> columns(size_t(start[size_t(n)]));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int b = 0; b < n; ++b) columns[size_t(fill[size_t(b)]++)] = b;
  for_each_coupled_pair(system, [&](int p, int q) {
    if (p == fixed || q == fixed) return;
    columns[size_t(fill[size_t(row(p))]++)] = row(q);
    columns[size_t(fill[size_t(row(q))]++)] = row(p);
  });
  std::vector<int> compact_start(size_t(n) + 1, 0);
  size_t kept = 0;
  for (int b = 0; b < n; ++b) {
    const auto first = columns.begin() + start[size_t(b)];
    const auto last = columns.begin() + start[size_t(b) + 1];
    std::sort(first, last);
    const auto end = std::unique(first, last);
    // Compacting in place never overtakes the reading: kept ≤ start[b].
    kept = size_t(std::copy(first, end, columns.begin() + static_cast<std::ptrdiff_t>(kept)) - columns.begin());
    compact_start[size_t(b) + 1] = static_cast<int>(kept);
  }
  columns.resize(kept);
  return BlockSparse3(std::move(compact_start), std::move(columns));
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
  BlockSparse3 H = empty_hessian(system, fixed);
  auto row = [fixed](int p) { return (fixed >= 0 && p > fixed) ? p - 1 : p; };
  const Eigen::Matrix3d box = system.box.asDiagonal();
  for (const PeriodicBond& bond : system.bonds) {
    // ∂r/∂x_i = −n, ∂r/∂x_j = n: blocks k·n nᵀ on the diagonal, −k·n nᵀ off it.
    const Eigen::Vector3d n = length_gradient(arm(system.positions, box, bond.i, bond.j, bond.shift));
    const Eigen::Matrix3d K = bond.stiffness * n * n.transpose();
    const bool has_i = bond.i != fixed, has_j = bond.j != fixed;
    if (has_i) H.add(row(bond.i), row(bond.i), K);
    if (has_j) H.add(row(bond.j), row(bond.j), K);
    if (has_i && has_j) {
      H.add(row(bond.i), row(bond.j), -K);
      H.add(row(bond.j), row(bond.i), -K);
    }
  }
  for (const PeriodicAngle& spring : system.angles) {
    const Eigen::Vector3d a = arm(system.positions, box, spring.vertex, spring.arm1, spring.shift1);
    const Eigen::Vector3d b = arm(system.positions, box, spring.vertex, spring.arm2, spring.shift2);
    const AngleParticleGradients g = angle_particle_gradients(spring, a, b);
    for (int p = 0; p < 3; ++p) {
      if (g.particle[p] == fixed) continue;
      for (int q = 0; q < 3; ++q) {
        if (g.particle[q] == fixed) continue;
        H.add(row(g.particle[p]), row(g.particle[q]), spring.stiffness * g.g[p] * g.g[q].transpose());
      }
    }
  }
  return H;
}

Eigen::SparseMatrix<double> assemble_hessian_upper(const SpringSystem& system) {
  return assemble_hessian_blocks(system, -1).upper();
}

RelaxedStiffness relaxed_stiffness(const SpringSystem& system, const Eigen::Matrix<double, 6, Eigen::Dynamic>& S,
                                   const MultiVector& U, int fixed) {
  const Eigen::Index m = S.cols();
  RelaxedStiffness out;
  out.solved.setZero(m, m);
  out.mixed.setZero(6, m);
  Eigen::VectorXd magnitude_sum = Eigen::VectorXd::Zero(m), energy_sum = Eigen::VectorXd::Zero(m);
  // Particle p's rows of U (zero for the fixed particle).
  auto displacement = [&](int p, Eigen::Matrix<double, 3, Eigen::Dynamic>& u) {
    if (p == fixed) {
      u.setZero(3, m);
      return;
    }
    const Eigen::Index row = 3 * static_cast<Eigen::Index>((fixed >= 0 && p > fixed) ? p - 1 : p);
    u = U.middleRows(row, 3);
  };
  Eigen::Matrix<double, 3, Eigen::Dynamic> u(3, m);
  Eigen::RowVectorXd delta(m), size(m);  // δ per column, and the magnitudes it is summed from
  for_each_spring_gradient(system, [&](double k, int count, const int* particle,
                                       const Eigen::Vector3d* gradient, const Vector6d& strain) {
    delta.noalias() = strain.transpose() * S;
    size = delta.cwiseAbs();
    for (int p = 0; p < count; ++p) {
      displacement(particle[p], u);
      delta.noalias() -= gradient[p].transpose() * u;
      size += gradient[p].cwiseAbs().transpose() * u.cwiseAbs();
    }
    out.solved.noalias() += k * delta.transpose() * delta;
    out.mixed.noalias() += k * strain * delta;
    magnitude_sum += (std::abs(k) * delta.cwiseAbs().cwiseProduct(size)).transpose();
    energy_sum += (std::abs(k) * delta.cwiseAbs2()).transpose();
  });
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double springs = static_cast<double>(system.bonds.size() + system.angles.size());
  out.rounding = 4.0 * eps * magnitude_sum + eps * std::sqrt(std::max(springs, 1.0)) * energy_sum;
  // Exactly symmetric (the rank-one updates round both triangles alike, but say so explicitly).
  out.solved = 0.5 * (out.solved + out.solved.transpose()).eval();
  return out;
}

std::vector<double> spring_hessian_weights(const SpringSystem& system) {
  std::vector<double> weight;
  weight.reserve(system.bonds.size() + system.angles.size());
  for_each_spring_gradient(system, [&](double k, int count, const int*, const Eigen::Vector3d* g,
                                       const Vector6d&) {
    double trace = 0.0;
    for (int p = 0; p < count; ++p) trace += g[p].squaredNorm();
    weight.push_back(std::abs(k) * trace);
  });
  return weight;
}

double hessian_trace(const SpringSystem& system) {
  double trace = 0.0;
  for (double w : spring_hessian_weights(system)) trace += w;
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
