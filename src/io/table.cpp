#include "io/table.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <ostream>

namespace qrl::internal {

void print_ensemble(std::ostream& out, const EnsembleResult& result) {
  const size_t n = result.realizations.size();
  out << fmt::format("Stiffness C (Voigt 11 22 33 23 13 12, engineering shear), mean of {} realization{}:\n",
                     n, n == 1 ? "" : "s");
  for (int i = 0; i < 6; ++i) {
    out << " ";
    for (int j = 0; j < 6; ++j) out << fmt::format(" {:12.6f}", result.stiffness_mean(i, j));
    out << "\n";
  }
  out << fmt::format("\n{:<6} {:>14} {:>12} {:>12}\n", "", "mean", "std", "sem");
  for (size_t k = 0; k < result.names.size(); ++k) {
    const auto& s = result.statistics[k];
    out << fmt::format("{:<6} {:>14.8g} {:>12.3g} {:>12.3g}\n", result.names[k], s.mean, s.std, s.sem);
  }
  double residual = 0, asym = 0, min_eig = 1e300, min_rcond = 1e300;
  int relaxed = 0;
  for (const auto& r : result.realizations) {
    const auto& d = r.stiffness.diagnostics;
    residual = std::max(residual, d.residual);
    asym = std::max(asym, d.asymmetry);
    min_eig = std::min(min_eig, d.min_eigenvalue_C);
    if (d.rcond == d.rcond) min_rcond = std::min(min_rcond, d.rcond);
    relaxed += d.relaxed ? 1 : 0;
  }
  const auto& d0 = result.realizations.front().stiffness.diagnostics;
  out << fmt::format("\nDiagnostics: solver {}, stability by {}, relaxed {}/{}, max residual "
                     "|HU-Xi|/|Xi| {:.2e}, min eigenvalue of C {:.6g}, max |C-C^T| {:.2e}",
                     d0.solver, d0.stability.empty() ? "-" : d0.stability, relaxed, n, residual,
                     min_eig, asym);
  if (min_rcond < 1e300) out << fmt::format(", min rcond {:.2e}", min_rcond);
  if (d0.solver == "none") out << "\n  (no relaxation: the non-affine forces vanish, C = Born term)";
  out << "\n";
}

}  // namespace qrl::internal
