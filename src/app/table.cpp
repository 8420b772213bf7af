#include "app/table.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <ostream>

namespace qrl::internal {

namespace {

// A value, or '–' where it was not measured (NaN).
std::string value_or_dash(double v, const char* format) {
  return std::isnan(v) ? std::string("–") : fmt::format(format, v);
}

}  // namespace

const char* constants_definition(const EnsembleResult& result) {
  const bool complete = result.realizations.empty() || result.realizations.front().stiffness.complete;
  return complete ? "cubic averages of the full C: C11 = (C_11 + C_22 + C_33)/3, C12 = (C_12 + C_13 + C_23)/3, "
                    "C44 = (C_44 + C_55 + C_66)/3"
                  : "the paper's, from the applied strains e11 and e12 only: C11 = C_11, "
                    "C12 = (C_21 + C_31)/2, C44 = C_66; entries of C and moduli not measured are null in the JSON, – in the table";
}

void print_ensemble(std::ostream& out, const EnsembleResult& result) {
  const size_t n = result.realizations.size();
  out << fmt::format("Stiffness C (Voigt 11 22 33 23 13 12, engineering shear), mean of {} realization{}:\n",
                     n, n == 1 ? "" : "s");
  for (int i = 0; i < 6; ++i) {
    out << " ";
    for (int j = 0; j < 6; ++j) out << fmt::format(" {:>12}", value_or_dash(result.stiffness_mean(i, j), "{:.6f}"));
    out << "\n";
  }
  out << fmt::format("\n{:<6} {:>14} {:>12} {:>12}\n", "", "mean", "std", "sem");
  for (size_t k = 0; k < result.names.size(); ++k) {
    const auto& s = result.statistics[k];
    out << fmt::format("{:<6} {:>14} {:>12} {:>12}\n", result.names[k], value_or_dash(s.mean, "{:.8g}"),
                       value_or_dash(s.std, "{:.3g}"), value_or_dash(s.sem, "{:.3g}"));
  }
  out << "C11, C12, C44: " << constants_definition(result) << "\n";
  // Not measured (NaN, C not complete): passed over; '–' if no realization has it.
  double residual = 0, asym = -1, min_eig = 1e300, min_rcond = 1e300;
  int relaxed = 0;
  for (const auto& r : result.realizations) {
    const auto& d = r.stiffness.diagnostics;
    residual = std::max(residual, d.residual);
    if (!std::isnan(d.asymmetry)) asym = std::max(asym, d.asymmetry);
    min_eig = std::min(min_eig, d.min_eigenvalue_C);
    if (d.rcond == d.rcond) min_rcond = std::min(min_rcond, d.rcond);
    relaxed += d.relaxed ? 1 : 0;
  }
  const auto& d0 = result.realizations.front().stiffness.diagnostics;
  out << fmt::format("\nDiagnostics: solver {}, stability by {}, relaxed {}/{}, max residual "
                     "|HU-Xi|/|Xi| {:.2e}, min eigenvalue of C {}, max |C-C^T| {}",
                     d0.solver, d0.stability == Stability::not_examined ? "-" : to_string(d0.stability), relaxed, n, residual,
                     min_eig < 1e300 ? fmt::format("{:.6g}", min_eig) : std::string("–"),
                     asym >= 0 ? fmt::format("{:.2e}", asym) : std::string("–"));
  if (min_rcond < 1e300) out << fmt::format(", min rcond {:.2e}", min_rcond);
  if (d0.solver == "none") out << "\n  (no relaxation: the non-affine forces vanish, C = Born term)";
  out << "\n";
}

}  // namespace qrl::internal
