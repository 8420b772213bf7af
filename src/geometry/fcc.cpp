#include <array>
#include <cmath>
#include <cstddef>

#include "geometry/displacement.hpp"

namespace qrl::internal {

std::vector<Eigen::Vector3d> fcc_sites(int cells, double d) {
  // Integer offsets (in units of a) of the four sites of a cubic cell; n + m + k stays even.
  static constexpr std::array<std::array<int, 3>, 4> basis{{{0, 0, 0}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}}};
  const double a = d / std::sqrt(2.0);
  std::vector<Eigen::Vector3d> sites;
  sites.reserve(4 * static_cast<std::size_t>(cells) * cells * cells);
  for (int cz = 0; cz < cells; ++cz)
    for (int cy = 0; cy < cells; ++cy)
      for (int cx = 0; cx < cells; ++cx)
        for (const auto& b : basis)
          sites.emplace_back(a * (2 * cx + b[0]), a * (2 * cy + b[1]), a * (2 * cz + b[2]));
  return sites;
}

}  // namespace qrl::internal
