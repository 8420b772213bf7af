// One line per result, as Ceres's Summary::BriefReport: what was computed, how it is certified and
// what it cost, for logs and notebooks (the tools keep their own tables).
#include <cmath>
#include <string>

#include "common/text.hpp"
#include "qrl/fracture.hpp"
#include "qrl/stiffness.hpp"

namespace qrl {

std::string brief_report(const StiffnessResult& result) {
  const StiffnessDiagnostics& d = result.diagnostics;
  std::string route = d.solver;
  if (d.stability != Stability::not_examined) route += ", stability " + std::string(to_string(d.stability));
  if (!d.fallback.empty()) route += ", fallback: " + d.fallback;
  const std::string iterations = d.iterations > 0 ? ", " + std::to_string(d.iterations) + " CG iterations" : "";
  const std::string error = std::isnan(d.error_estimate) ? "no error estimate"
                                                         : "error estimate " + internal::significant(d.error_estimate, 2);
  return internal::printf_text("C11 %.6g C12 %.6g C44 %.6g (%s%s); %s (%s%s); %.3g s",
                               result.paper.C11, result.paper.C12, result.paper.C44,
                               result.complete ? "full C" : "cubic entries only",
                               d.relaxed ? "" : ", not relaxed: the Born term", error.c_str(), route.c_str(),
                               iterations.c_str(), result.timings.total);
}

std::string brief_report(const FractureResult& result) {
  const long events = static_cast<long>(result.events.size());
  const std::string end = fracture_failed(result.stop_reason)
                              ? "failed after " + std::to_string(events) + " breaks"
                              : "stopped after " + std::to_string(events) + " breaks, not failed";
  const std::string peak = result.peak_event >= 0
                               ? internal::printf_text("strength %.6g at strain %.6g after %ld breaks",
                                                       result.strength, result.strain_at_peak, result.peak_event + 1)
                               : std::string("no event");
  return internal::printf_text("%s; %s (%s), %d rattlers; largest load error %.2g, residual %.2g; route %s, "
                               "%ld refreshes; %.3g s",
                               peak.c_str(), end.c_str(), to_string(result.stop_reason), result.rattlers,
                               result.max_load_error, result.max_residual, to_string(result.route),
                               result.refreshes, result.wall_seconds);
}

}  // namespace qrl
