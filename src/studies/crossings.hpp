#pragma once
// Where a swept quantity crosses a level. (The sweep CSV tables are the io layer's:
// studies/sweep_csv.hpp.)
#include <string>
#include <vector>

#include "qrl/sweep.hpp"

namespace qrl::internal {

// Where the mean of a quantity crosses a level, by linear interpolation between consecutive
// stable points (x = the swept value). sigma propagates the two points' standard errors as
// independent: σ_x = |Δx/Δy|·sqrt((1 − t)²σ₁² + t²σ₂²), t the interpolation weight. Because
// every point uses the same seed, the points' errors are in fact strongly correlated, and the
// crossing's statistical error is better estimated from the crossings of the single realizations
// (per_realization_*), which are computed when the point data hold realizations.
struct Crossing {
  double x = 0, sigma = 0;
  double x1 = 0, x2 = 0;  // the bracketing points
  double y1 = 0, y2 = 0;
  int realizations_crossing = 0;  // realizations whose own curve crosses the level in [x1, x2]
  double per_realization_mean = 0, per_realization_sem = 0;  // NaN when no realization data
  double per_realization_std = 0;
};
std::vector<Crossing> find_crossings(const SweepResult& result, const std::string& quantity,
                                     double level);

}  // namespace qrl::internal
