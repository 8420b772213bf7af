#include <cmath>

#include "qrl/elasticity.hpp"

namespace qrl {

Statistic summarize(const std::vector<double>& samples) {
  Statistic s;
  const auto n = static_cast<double>(samples.size());
  if (samples.empty()) return s;
  double sum = 0.0;
  for (double v : samples) sum += v;
  s.mean = sum / n;
  if (samples.size() > 1) {
    double sq = 0.0;
    for (double v : samples) sq += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(sq / (n - 1.0));
    s.sem = s.std / std::sqrt(n);
  }
  return s;
}

}  // namespace qrl
