// connect_springs (conventions §3): bonds from a cell-list neighbour search, angle springs on the
// triangles of the bond shell (angle_min, cutoff).
//
// Output order, deterministic and independent of the cell grid: bonds sorted by (i, j) with i < j;
// triangles sorted by their particle indices i < j < k, each giving the angle springs at i (arms j,
// k), at j (arms i, k) and at k (arms i, j), in that order.
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "common/interrupt.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"

namespace qrl {

namespace {

// The passes over particles (and triangles) poll the interrupt check every this many: at most a
// few milliseconds apart.
constexpr int kPollInterval = 4096;

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The minimum image, bit for bit as Network::minimum_image computes it (so that rest lengths equal
// what any later evaluation of the network gives); the division and rounding are skipped for
// components already within half a box, where they would subtract 0.
Eigen::Vector3d minimum_image(const Eigen::Vector3d& delta, const Eigen::Vector3d& box,
                              const Eigen::Vector3d& half_box) {
  Eigen::Vector3d r = delta;
  for (int c = 0; c < 3; ++c)
    if (std::abs(r[c]) > half_box[c]) r[c] -= box[c] * std::nearbyint(r[c] / box[c]);
  return r;
}

// Particles binned into a periodic grid of cells at least `cutoff` wide along each axis, so that
// a pair closer than cutoff lies in one cell or in two adjacent ones.
class CellGrid {
 public:
  CellGrid(const Eigen::Vector3d& box, double cutoff,
           const std::vector<Eigen::Vector3d>& positions) {
    const auto n = static_cast<double>(positions.size());
    // A cell wider than needed is still correct; the cap keeps the cell count near the particle
    // count when the cutoff is tiny compared with the box.
    const double max_per_axis = std::max(1.0, std::ceil(std::cbrt(n)));
    for (int c = 0; c < 3; ++c) {
      // The margin keeps cells strictly wider than the cutoff, so that rounding in the binning
      // below cannot put a pair closer than cutoff two cells apart.
      const double fit = std::floor(box[c] / (cutoff * (1.0 + 1e-9)));
      dims_[c] = static_cast<int>(std::clamp(fit, 1.0, max_per_axis));
      width_[c] = box[c] / dims_[c];
    }
    cell_of_.resize(positions.size());
    start_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
    for (std::size_t p = 0; p < positions.size(); ++p) {
      cell_of_[p] = cell_index(positions[p], box);
      ++start_[cell_of_[p] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    // Counting sort: particles of a cell stay in ascending index order.
    members_.resize(positions.size());
    member_positions_.resize(positions.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t p = 0; p < positions.size(); ++p) {
      const int slot = fill[cell_of_[p]]++;
      members_[slot] = static_cast<int>(p);
      member_positions_[slot] = positions[p];
    }
    build_neighbour_cells();
  }

  int cell_of(int particle) const { return cell_of_[particle]; }
  // The distinct cells equal or adjacent to `cell`, periodically wrapped (fewer than 27 when the
  // grid has fewer than three cells along an axis).
  const int* neighbours_begin(int cell) const { return &neighbours_[neighbour_start_[cell]]; }
  const int* neighbours_end(int cell) const { return &neighbours_[0] + neighbour_start_[cell + 1]; }
  // The members of a cell occupy slots [start(cell), start(cell + 1)).
  int start(int cell) const { return start_[cell]; }
  int member(int slot) const { return members_[slot]; }
  const Eigen::Vector3d& member_position(int slot) const { return member_positions_[slot]; }

 private:
  int cell_index(const Eigen::Vector3d& x, const Eigen::Vector3d& box) const {
    int index = 0;
    for (int c = 2; c >= 0; --c) {
      const double wrapped = x[c] - box[c] * std::floor(x[c] / box[c]);
      const int k = std::min(static_cast<int>(wrapped / width_[c]), dims_[c] - 1);
      index = index * dims_[c] + k;
    }
    return index;
  }

  void build_neighbour_cells() {
    const int cells = dims_[0] * dims_[1] * dims_[2];
    neighbour_start_.assign(cells + 1, 0);
    neighbours_.reserve(static_cast<std::size_t>(cells) * 27);
    for (int cell = 0; cell < cells; ++cell) {
      const int coord[3] = {cell % dims_[0], (cell / dims_[0]) % dims_[1],
                            cell / (dims_[0] * dims_[1])};
      // Per axis: the cells at offsets −1, 0, +1, or all of them when there are fewer than three
      // (so that no cell, and no pair, is visited twice).
      int axis_cells[3][3];
      int axis_count[3];
      for (int c = 0; c < 3; ++c) {
        axis_count[c] = std::min(dims_[c], 3);
        for (int k = 0; k < axis_count[c]; ++k)
          axis_cells[c][k] = dims_[c] < 3 ? k : (coord[c] + k - 1 + dims_[c]) % dims_[c];
      }
      for (int z = 0; z < axis_count[2]; ++z)
        for (int y = 0; y < axis_count[1]; ++y)
          for (int x = 0; x < axis_count[0]; ++x)
            neighbours_.push_back((axis_cells[2][z] * dims_[1] + axis_cells[1][y]) * dims_[0] +
                                  axis_cells[0][x]);
      neighbour_start_[cell + 1] = static_cast<int>(neighbours_.size());
    }
  }

  int dims_[3];
  double width_[3];
  std::vector<int> cell_of_;
  std::vector<int> start_;
  std::vector<int> members_;
  std::vector<Eigen::Vector3d> member_positions_;
  std::vector<int> neighbour_start_;
  std::vector<int> neighbours_;
};

// A bond i–j (i < j) whose length lies in (angle_min, cutoff): a possible triangle side.
struct ShellBond {
  int j;
  double length;
  Eigen::Vector3d arm;  // minimum image of x_j − x_i
};

// Shell bonds grouped by their lower index i: those of i at [start[i], start[i + 1]), sorted by j.
struct Shell {
  std::vector<int> start;
  std::vector<ShellBond> bonds;
};

void check_inputs(const Eigen::Vector3d& box, const std::vector<Eigen::Vector3d>& positions,
                  const SpringRules& rules) {
  if (!(std::isfinite(rules.cutoff) && rules.cutoff > 0.0))
    throw InvalidInput("cutoff = " + number_text(rules.cutoff) +
                       " is out of range: allowed is a finite cutoff > 0");
  if (!(std::isfinite(rules.angle_min) && rules.angle_min >= 0.0))
    throw InvalidInput("angle_min = " + number_text(rules.angle_min) +
                       " is out of range: allowed is a finite angle_min >= 0");
  if (!(std::isfinite(rules.d) && rules.d > 0.0))
    throw InvalidInput("d = " + number_text(rules.d) +
                       " is out of range: allowed is a finite d > 0");
  if (!(std::isfinite(rules.c_L) && std::isfinite(rules.c_phi0)))
    throw InvalidInput("stiffness scales c_L = " + number_text(rules.c_L) +
                       ", c_phi0 = " + number_text(rules.c_phi0) + " must be finite");
  if (!(box.allFinite() && (box.array() > 0.0).all()))
    throw InvalidInput("box " + number_text(box[0]) + " x " + number_text(box[1]) + " x " +
                       number_text(box[2]) + " is invalid: every side must be finite and > 0");
  if ((box.array() < 2.0 * rules.cutoff).any())
    throw InvalidInput("box " + number_text(box[0]) + " x " + number_text(box[1]) + " x " +
                       number_text(box[2]) + " is too small: every side must be >= 2*cutoff = " +
                       number_text(2.0 * rules.cutoff) + " so that the minimum image is unique");
  if (positions.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InvalidInput("too many particles: " + std::to_string(positions.size()) +
                       " exceeds the largest index " +
                       std::to_string(std::numeric_limits<int>::max()));
  for (std::size_t p = 0; p < positions.size(); ++p)
    if (!positions[p].allFinite())
      throw InvalidInput("position of particle " + std::to_string(p) + " is not finite");
}

// Every pair closer than cutoff (compared as squares, r² < cutoff²), added to the network in (i, j)
// order; the shell bonds among them are collected into `shell` when it is given. The search runs
// on threads over fixed chunks of particles i, each chunk's pairs kept in order and added chunk by
// chunk: the network is the same, bit for bit, on any thread count. `interrupt` is polled at
// every chunk (on the threads: a chunk seeing it set skips its work, the throw comes after).
void add_bonds(const Eigen::Vector3d& box, const std::vector<Eigen::Vector3d>& positions,
               const SpringRules& rules, Network& network, Shell* shell,
               const InterruptCheck& interrupt) {
  const int n = static_cast<int>(positions.size());
  const Eigen::Vector3d half_box = 0.5 * box;
  const double cutoff2 = rules.cutoff * rules.cutoff;
  const double angle_min2 = rules.angle_min * rules.angle_min;
  const CellGrid grid(box, rules.cutoff, positions);

  struct Found {
    int j;
    double length2;
    Eigen::Vector3d arm;
  };
  struct Chunk {
    std::vector<int> count;     // pairs of each particle of the chunk
    std::vector<Found> found;   // the chunk's pairs, by i then j
  };
  constexpr int kChunk = 4096;
  const int chunks = (n + kChunk - 1) / kChunk;
  std::vector<Chunk> results(static_cast<std::size_t>(chunks));
  std::atomic<bool> interrupted{false};
#pragma omp parallel for schedule(dynamic, 1) if (chunks > 4)
  for (int c = 0; c < chunks; ++c) {
    if (interrupted.load(std::memory_order_relaxed) || (interrupt && interrupt())) {
      interrupted.store(true, std::memory_order_relaxed);
      continue;
    }
    Chunk& chunk = results[static_cast<std::size_t>(c)];
    const int first = c * kChunk, last = std::min(n, first + kChunk);
    chunk.count.assign(static_cast<std::size_t>(last - first), 0);
    for (int i = first; i < last; ++i) {
      const std::size_t begin = chunk.found.size();
      const Eigen::Vector3d& xi = positions[i];
      const int cell = grid.cell_of(i);
      for (const int* nb = grid.neighbours_begin(cell); nb != grid.neighbours_end(cell); ++nb) {
        for (int slot = grid.start(*nb); slot < grid.start(*nb + 1); ++slot) {
          const int j = grid.member(slot);
          if (j <= i) continue;
          const Eigen::Vector3d arm = minimum_image(grid.member_position(slot) - xi, box, half_box);
          const double length2 = arm.squaredNorm();
          if (length2 < cutoff2) chunk.found.push_back({j, length2, arm});
        }
      }
      std::sort(chunk.found.begin() + static_cast<std::ptrdiff_t>(begin), chunk.found.end(),
                [](const Found& a, const Found& b) { return a.j < b.j; });
      chunk.count[static_cast<std::size_t>(i - first)] = static_cast<int>(chunk.found.size() - begin);
    }
  }
  if (interrupted.load()) throw Interrupted("connect_springs: interrupted");
  if (shell) shell->start.assign(n + 1, 0);
  for (int c = 0; c < chunks; ++c) {
    internal::throw_if_interrupted(interrupt, "connect_springs");
    Chunk& chunk = results[static_cast<std::size_t>(c)];
    std::size_t next = 0;
    for (int i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const int count = chunk.count[static_cast<std::size_t>(i - c * kChunk)];
      for (int k = 0; k < count; ++k) {
        const Found& f = chunk.found[next++];
        const double length = std::sqrt(f.length2);
        network.add_bond(i, f.j, length, rules.c_L * rules.d / length);
        if (shell && f.length2 > angle_min2) shell->bonds.push_back({f.j, length, f.arm});
      }
      if (shell) shell->start[i + 1] = static_cast<int>(shell->bonds.size());
    }
    Chunk().found.swap(chunk.found);  // done with it
  }
}

// A triangle i < j < k of shell bonds, by the slots of its sides i–j, j–k and i–k in the shell.
struct Triangle {
  int i, j, k;
  int ij, jk, ik;
};

// Every triangle whose three sides lie in the shell and close in the infinite periodic lattice.
//
// conventions §3 asks for arms r_ij, r_ik (minimum images from the vertex) with the third side
// |r_ik − r_ij| in the shell. As |r_ik − r_ij| < cutoff ≤ L/2, that vector is then itself the
// minimum image r_jk, so the triangle is exactly: i–j, i–k and j–k are shell bonds and their images
// close, r_ij + r_jk = r_ik. Otherwise r_ij + r_jk − r_ik is a nonzero box vector, of length
// ≥ 2·cutoff (this is what happens at N = 3 for triples whose pairwise minimum images are all
// short). A closing triangle is seen the same from every corner, with minimum-image arms, and one
// index triple can close in one way only (each pair has a single image within cutoff), so each
// triangle is found exactly once: from its lowest index i, over pairs of shell bonds i–j, j–k.
std::vector<Triangle> find_triangles(const Shell& shell, double cutoff, const InterruptCheck& interrupt) {
  const int n = static_cast<int>(shell.start.size()) - 1;
  const double cutoff2 = cutoff * cutoff;
  std::vector<Triangle> triangles;
  // slot_from_i[k]: the slot of the shell bond i–k for the current i, or −1.
  std::vector<int> slot_from_i(n, -1);
  for (int i = 0; i < n; ++i) {
    if (i % kPollInterval == 0) internal::throw_if_interrupted(interrupt, "connect_springs");
    for (int ik = shell.start[i]; ik < shell.start[i + 1]; ++ik)
      slot_from_i[shell.bonds[ik].j] = ik;
    for (int ij = shell.start[i]; ij < shell.start[i + 1]; ++ij) {
      const int j = shell.bonds[ij].j;
      for (int jk = shell.start[j]; jk < shell.start[j + 1]; ++jk) {
        const int k = shell.bonds[jk].j;
        const int ik = slot_from_i[k];
        if (ik < 0) continue;
        const Eigen::Vector3d gap = shell.bonds[ij].arm + shell.bonds[jk].arm - shell.bonds[ik].arm;
        if (gap.squaredNorm() < cutoff2) triangles.push_back({i, j, k, ij, jk, ik});
      }
    }
    for (int ik = shell.start[i]; ik < shell.start[i + 1]; ++ik)
      slot_from_i[shell.bonds[ik].j] = -1;
  }
  return triangles;
}

void add_angles(const Shell& shell, const std::vector<Triangle>& triangles,
                const SpringRules& rules, Network& network, const InterruptCheck& interrupt) {
  const auto add = [&](int vertex, int arm1, int arm2, const Eigen::Vector3d& r1, double length1,
                       const Eigen::Vector3d& r2, double length2) {
    const double shorter = std::min(length1, length2) / rules.d;
    network.add_angle(vertex, arm1, arm2, std::atan2(r1.cross(r2).norm(), r1.dot(r2)),
                      rules.c_phi0 * shorter * shorter);
  };
  for (std::size_t index = 0; index < triangles.size(); ++index) {
    if (index % kPollInterval == 0) internal::throw_if_interrupted(interrupt, "connect_springs");
    const Triangle& t = triangles[index];
    const ShellBond& ij = shell.bonds[t.ij];
    const ShellBond& jk = shell.bonds[t.jk];
    const ShellBond& ik = shell.bonds[t.ik];
    add(t.i, t.j, t.k, ij.arm, ij.length, ik.arm, ik.length);
    add(t.j, t.i, t.k, -ij.arm, ij.length, jk.arm, jk.length);
    add(t.k, t.i, t.j, -ik.arm, ik.length, -jk.arm, jk.length);
  }
}

}  // namespace

Network connect_springs(const Eigen::Vector3d& box, const std::vector<Eigen::Vector3d>& positions,
                        const SpringRules& rules, const InterruptCheck& interrupt) {
  check_inputs(box, positions, rules);
  const bool with_angles = rules.c_phi0 != 0.0 && rules.angle_min < rules.cutoff;

  // Expected bond count: half the particles within cutoff at the mean density, plus a margin for
  // local fluctuations (only a reservation; exceeding it costs one reallocation).
  constexpr double pi = 3.14159265358979323846;
  const double n = static_cast<double>(positions.size());
  const double per_particle = n / box.prod() * 4.0 / 3.0 * pi * std::pow(rules.cutoff, 3);
  const double expected_bonds = std::min(0.55 * n * per_particle + 16.0, 0.5 * n * n);

  Network network(box);
  network.reserve(positions.size(), static_cast<std::size_t>(expected_bonds), 0);
  for (const Eigen::Vector3d& x : positions) network.add_particle(x);

  Shell shell;
  if (with_angles) {
    const double inner = std::min(rules.angle_min / rules.cutoff, 1.0);
    shell.bonds.reserve(static_cast<std::size_t>(expected_bonds * (1.0 - inner * inner * inner)));
  }
  add_bonds(box, positions, rules, network, with_angles ? &shell : nullptr, interrupt);
  if (with_angles) {
    const std::vector<Triangle> triangles = find_triangles(shell, rules.cutoff, interrupt);
    network.reserve(positions.size(), network.bonds().size(), 3 * triangles.size());
    add_angles(shell, triangles, rules, network, interrupt);
  }
  return network;
}

SpringRules spring_rules(const QrlParameters& p) {
  SpringRules rules;
  rules.cutoff = p.a_cut * p.d;
  rules.c_L = p.c_L;
  rules.d = p.d;
  rules.c_phi0 = has_angle_springs(p) ? p.c_phi0 * p.c_L * p.d * p.d : 0.0;
  rules.angle_min = p.L_min * p.d;
  return rules;
}

Network make_quasi_random_network(const QrlParameters& parameters, int realization,
                                  const InterruptCheck& interrupt) {
  validate(parameters);
  return connect_springs(lattice_box(parameters), quasi_random_sites(parameters, realization, interrupt),
                         spring_rules(parameters), interrupt);
}

}  // namespace qrl
