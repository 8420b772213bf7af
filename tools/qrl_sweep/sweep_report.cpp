#include "qrl_sweep/sweep_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <ostream>

#include "common/text.hpp"
#include "studies/crossings.hpp"

namespace qrl::internal {

void print_sweep_summary(std::ostream& out, const SweepResult& r) {
  const char* name = to_string(r.parameter);
  out << fmt::format("{:>10} {:>9} {:>22} {:>22} {:>12} {:>9} {:>9}  {}\n", name, "status",
                     "eta (mean +- sem)", "nu (mean +- sem)", "E", "bonds/p", "angles/p",
                     "solver, stability");
  for (const auto& p : r.points) {
    if (p.status == PointStatus::stable)
      out << fmt::format("{:>10} {:>9} {:>12.6f} +- {:<7.5f} {:>12.6f} +- {:<7.5f} {:>12.6g} {:>9.3f} {:>9.3f}  {}, {}\n",
                         shortest_text(p.value), "stable", p.eta.mean, p.eta.sem,
                         p.nu.mean, p.nu.sem, p.E.mean, p.bonds_per_particle.mean,
                         p.angles_per_particle.mean, p.solver, p.stability);
    else
      out << fmt::format("{:>10} {:>9} {:>22} {:>22} {:>12} {:>9.3f} {:>9.3f}  {}\n",
                         shortest_text(p.value), to_string(p.status),
                         "", "", "", p.bonds_per_particle.mean, p.angles_per_particle.mean,
                         p.message);
  }
}

void print_sweep_crossings(std::ostream& out, const SweepResult& r, const std::string& quantity,
                           double level) {
  const char* name = to_string(r.parameter);
  const auto crossings = find_crossings(r, quantity, level);
  if (crossings.empty()) {
    double lo = 0, hi = 0;
    bool any = false;
    for (const auto& p : r.points) {
      if (p.status != PointStatus::stable) continue;
      const double v = sweep_quantity(p, quantity).mean;
      lo = any ? std::min(lo, v) : v;
      hi = any ? std::max(hi, v) : v;
      any = true;
    }
    out << fmt::format("{} = {} is not crossed by the mean over the stable points (range {:.6g} .. {:.6g})\n",
                       quantity, level, lo, hi);
    return;
  }
  for (const auto& c : crossings) {
    out << fmt::format("{} = {} at {} = {:.5f} +- {:.5f} (linear interpolation between {} and {}: "
                       "{} = {:.6f} and {:.6f}; the two points' standard errors propagated as "
                       "independent)\n",
                       quantity, level, name, c.x, c.sigma, shortest_text(c.x1),
                       shortest_text(c.x2), quantity, c.y1, c.y2);
    if (c.realizations_crossing > 0)
      out << fmt::format("  per realization: {} of {} curves cross; their crossings {:.5f} +- {:.5f} "
                         "(mean +- standard error; std {:.5f})\n",
                         c.realizations_crossing, r.realizations, c.per_realization_mean,
                         c.per_realization_sem, c.per_realization_std);
  }
}

}  // namespace qrl::internal
