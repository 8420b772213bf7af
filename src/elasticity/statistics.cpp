#include <algorithm>
#include <cmath>

#include "qrl/elasticity.hpp"

namespace qrl {

Statistic summarize(const std::vector<double>& samples) {
  Statistic s;
  const auto n = static_cast<double>(samples.size());
  if (samples.empty()) return s;
  // A quantity not measured (NaN, e.g. A_U from the paper's load cases) stays not measured.
  for (double v : samples)
    if (std::isnan(v)) return {std::nan(""), std::nan(""), std::nan("")};
  // In units of a power of two near the largest sample (exact), so that sums and squares of
  // values near the ends of the double range neither overflow nor underflow.
  double largest = 0.0;
  for (double v : samples) largest = std::max(largest, std::abs(v));
  const double unit = (std::isfinite(largest) && largest > 0) ? std::ldexp(1.0, std::ilogb(largest)) : 1.0;
  double sum = 0.0;
  for (double v : samples) sum += v / unit;
  const double mean = sum / n;
  s.mean = mean * unit;
  if (samples.size() > 1) {
    double sq = 0.0;
    for (double v : samples) sq += (v / unit - mean) * (v / unit - mean);
    s.std = std::sqrt(sq / (n - 1.0)) * unit;
    s.sem = std::sqrt(sq / (n - 1.0)) / std::sqrt(n) * unit;
  }
  return s;
}

}  // namespace qrl
