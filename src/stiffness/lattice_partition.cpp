#include "stiffness/lattice_partition.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <tuple>
#include <utility>

#include "parallel/ranks.hpp"

namespace qrl::internal {

namespace {

// The slab of the site at x along the first axis: [r·L/P, (r + 1)·L/P).
int slab_of(double x, double side, int ranks) {
  return std::clamp(static_cast<int>(std::floor(x / side * ranks)), 0, ranks - 1);
}

// Distance along x from x to the slab [low, high), periodically (sites lie in [0, side)).
double distance_to_slab(double x, double low, double high, double side) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const double image : {x - side, x, x + side})
    nearest = std::min(nearest, std::max({low - image, image - high, 0.0}));
  return nearest;
}

}  // namespace

RankRegion rank_region(const QrlParameters& lattice, int realization) {
  validate(lattice);
  RankRegion region;
  region.ranks = rank_count();
  region.rank = this_rank();
  region.box = lattice_box(lattice);
  const std::vector<Eigen::Vector3d> sites = quasi_random_sites(lattice, realization);
  const SpringRules rules = spring_rules(lattice);
  region.sites = static_cast<long>(sites.size());
  const double side = region.box[0];
  const double low = side * region.rank / region.ranks, high = side * (region.rank + 1) / region.ranks;
  // The halo: every site nearer to the slab along x than the cutoff, with a relative margin far
  // above the rounding of these differences (a wider halo costs a few sites, a narrower one bonds).
  const double halo = rules.cutoff * (1.0 + 1e-9);
  region.owner.resize(sites.size());
  std::vector<Eigen::Vector3d> local;
  for (std::size_t s = 0; s < sites.size(); ++s) {
    region.owner[s] = slab_of(sites[s][0], side, region.ranks);
    if (region.owner[s] == region.rank || distance_to_slab(sites[s][0], low, high, side) < halo) {
      region.global_of.push_back(static_cast<int>(s));
      local.push_back(sites[s]);
    }
  }
  const Network all = connect_springs(region.box, local, rules);
  const auto owned = [&](int local_index) {
    return region.owner[size_t(region.global_of[size_t(local_index)])] == region.rank;
  };

  // H's couplings of the owned sites, from every spring at them (whoever owns the spring).
  const int n = static_cast<int>(local.size());
  std::vector<std::vector<int>> coupled(static_cast<std::size_t>(n));
  std::vector<int> springs_at(static_cast<std::size_t>(n), 0);
  const auto couple = [&](const int* particle, int count) {
    for (int a = 0; a < count; ++a) {
      if (!owned(particle[a])) continue;
      ++springs_at[size_t(particle[a])];
      for (int b = 0; b < count; ++b)
        if (b != a) coupled[size_t(particle[a])].push_back(particle[b]);
    }
  };
  region.network = Network(region.box);
  for (const Eigen::Vector3d& x : local) region.network.add_particle(x);
  for (const Bond& bond : all.bonds()) {
    const int particle[2] = {bond.i, bond.j};
    couple(particle, 2);
    if (owned(bond.i)) region.network.add_bond(bond.i, bond.j, bond.rest_length, bond.stiffness);
  }
  for (const AngleSpring& spring : all.angles()) {
    const int particle[3] = {spring.vertex, spring.arm1, spring.arm2};
    couple(particle, 3);
    if (owned(spring.vertex))
      region.network.add_angle(spring.vertex, spring.arm1, spring.arm2, spring.rest_angle, spring.stiffness);
  }
  for (int p = 0; p < n; ++p) {
    if (!owned(p)) continue;
    std::vector<int>& list = coupled[size_t(p)];
    list.push_back(p);  // the diagonal block, even for a site no spring touches
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    int here = 0;
    for (const int q : list) here += owned(q) ? 1 : 0;
    region.coupled_here.push_back(here);
    region.coupled_elsewhere.push_back(static_cast<int>(list.size()) - here);
    region.fewest_springs = std::min(region.fewest_springs, springs_at[size_t(p)]);
    std::vector<int>().swap(list);
  }
  return region;
}

namespace {

// Bytes of a vector of plain records, and back (the gather of the test hook).
template <class T>
std::string bytes_of(const std::vector<T>& records) {
  return std::string(reinterpret_cast<const char*>(records.data()), records.size() * sizeof(T));
}
template <class T>
void append_records(const std::string& bytes, std::vector<T>& records) {
  const std::size_t first = records.size();
  records.resize(first + bytes.size() / sizeof(T));
  std::memcpy(static_cast<void*>(records.data() + first), bytes.data(), bytes.size());
}

}  // namespace

Network gather_distributed_network(const QrlParameters& lattice, int realization) {
  RankRegion region = rank_region(lattice, realization);
  std::vector<Bond> bonds = region.network.bonds();
  std::vector<AngleSpring> angles = region.network.angles();
  for (Bond& b : bonds) b.i = region.global_of[size_t(b.i)], b.j = region.global_of[size_t(b.j)];
  for (AngleSpring& a : angles) {
    a.vertex = region.global_of[size_t(a.vertex)];
    a.arm1 = region.global_of[size_t(a.arm1)];
    a.arm2 = region.global_of[size_t(a.arm2)];
  }
  const std::vector<std::string> all_bonds = all_gather(bytes_of(bonds));
  const std::vector<std::string> all_angles = all_gather(bytes_of(angles));
  if (region.rank != 0) return Network(region.box);
  bonds.clear();
  angles.clear();
  for (const std::string& part : all_bonds) append_records(part, bonds);
  for (const std::string& part : all_angles) append_records(part, angles);
  std::sort(bonds.begin(), bonds.end(),
            [](const Bond& a, const Bond& b) { return std::make_pair(a.i, a.j) < std::make_pair(b.i, b.j); });
  std::sort(angles.begin(), angles.end(), [](const AngleSpring& a, const AngleSpring& b) {
    return std::make_tuple(a.vertex, a.arm1, a.arm2) < std::make_tuple(b.vertex, b.arm1, b.arm2);
  });
  Network gathered(region.box);
  for (const Eigen::Vector3d& x : quasi_random_sites(lattice, realization)) gathered.add_particle(x);
  for (const Bond& b : bonds) gathered.add_bond(b.i, b.j, b.rest_length, b.stiffness);
  for (const AngleSpring& a : angles) gathered.add_angle(a.vertex, a.arm1, a.arm2, a.rest_angle, a.stiffness);
  return gathered;
}

}  // namespace qrl::internal
