#include "qrl_fracture/fracture_report.hpp"

#include <fmt/format.h>
#include <sys/resource.h>

#include <cmath>
#include <sstream>

#include "app/gnuplot.hpp"
#include "app/json_report.hpp"

namespace qrl::internal {

nlohmann::json fracture_json(const FractureResult& r, const FractureOptions& o, const Network& network,
                             const nlohmann::json& parameters, double peak_mb) {
  const long events = static_cast<long>(r.events.size());
  nlohmann::json j;
  j["parameters"] = parameters;
  j["network"] = {{"particles", network.particle_count()},
                  {"bonds", network.bonds().size()},
                  {"angles", network.angles().size()}};
  j["model"] = {
      {"criterion", "a bond breaks when its elongation strain (r - r0)/r0 reaches break_strain; "
                    "compression never breaks a bond; an angle spring is removed with either arm bond"},
      {"break_strain", o.break_strain},
      {"load", to_string(r.load)},
      {"direction", {r.direction.x(), r.direction.y(), r.direction.z()}},
      {"method", "sequentially linear: the exact relaxed linear response of each damaged state"},
      {"rattlers", "mechanisms left by a break are pruned with their springs (they carry no load)"},
      {"stop_fraction", o.stop_fraction},
      {"max_breaks", o.max_breaks},
      {"stop_at", to_string(o.stop_rule)},
      {"peak_rule", {{"modulus_fraction", o.peak_modulus_fraction},
                     {"stress_fraction", o.peak_stress_fraction},
                     {"window", o.peak_window},
                     {"rule", "stop_at peak: stop at the first event where the modulus along m is below "
                              "modulus_fraction of the peak event's and the last `window` events' stresses "
                              "along m are all below stress_fraction of the peak"}}},
      {"route", to_string(r.route)}};
  j["strength"] = r.strength;
  j["strain_at_peak"] = r.strain_at_peak;
  j["breaks_to_peak"] = r.peak_event + 1;
  // breaks: the events run; failed: whether the run ended because the specimen failed
  // (qrl::fracture_failed); breaks_to_failure: the events when it did, else null.
  const bool failed = fracture_failed(r.stop_reason);
  j["breaks"] = events;
  j["failed"] = failed;
  j["breaks_to_failure"] = failed ? nlohmann::json(events) : nlohmann::json(nullptr);
  j["stop_reason"] = to_string(r.stop_reason);
  j["initial_modulus"] = r.initial_modulus;
  j["final_modulus"] = r.final_modulus;
  j["initial_stiffness"] = matrix_json(r.initial_C);
  j["final_stiffness"] = matrix_json(r.final_C);
  j["rattlers"] = r.rattlers;
  j["refactorizations"] = r.refactorizations;
  j["max_residual"] = r.max_residual;
  j["certificate"] = {
      {"load_tolerance", o.load_tolerance},
      {"max_load_error", r.max_load_error},
      {"min_gap", std::isfinite(r.min_gap) ? nlohmann::json(r.min_gap) : nlohmann::json()},
      {"refreshes", r.refreshes},
      {"refinements", r.refinements},
      {"method", "each event's load factor carries a first-order error estimate from the state's true "
                 "residual (delta = H^-1 R e); the bond chosen is certified when no bond's load interval "
                 "crosses the tie threshold, else the state is refactorised and refined, else refused"}};
  j["factor_nonzeros"] = r.factor_nonzeros;
  j["timings_s"] = {{"setup", r.setup_seconds},
                    {"events", r.event_seconds},
                    {"per_event", events > 0 ? r.event_seconds / static_cast<double>(events) : 0.0},
                    {"total", r.wall_seconds}};
  j["peak_resident_mb"] = peak_mb;
  return j;
}

void plot_stress_strain_png(const std::string& path, const FractureResult& r, const std::string& title) {
  GnuplotFolder folder;
  // The events, and their envelope: the origin, then each event that strains the specimen more
  // than every one before it (the saw-tooth's outer tips: the stress-strain curve of the test).
  std::ostringstream events, envelope;
  envelope << "0 0\n";
  double widest = 0;
  for (const FractureEvent& e : r.events) {
    events << fmt::format("{:.9e} {:.9e}\n", e.strain_m, e.stress_m);
    if (e.strain_m > widest) {
      widest = e.strain_m;
      envelope << fmt::format("{:.9e} {:.9e}\n", e.strain_m, e.stress_m);
    }
  }
  if (r.events.empty()) events << "0 0\n";
  folder.write("events.dat", events.str());
  folder.write("envelope.dat", envelope.str());
  std::ostringstream out;
  out << "set terminal pngcairo size 900,650 enhanced font 'sans,11'\n"
      << "set output " << gnuplot_quoted(GnuplotFolder::kImage) << "\n"
      << "set xlabel 'strain along m at the break, m.eps.m'\n"
      << "set ylabel 'stress along m at the break, m.sigma.m'\n"
      << "set title " << gnuplot_quoted(title) << " noenhanced\n"
      << "set grid lc rgb '#dddddd'\nset key top right\n"
      << "plot " << gnuplot_quoted("events.dat")
      << " using 1:2 with points pt 7 ps 0.3 lc rgb '#9090c0' title 'events', "
      << gnuplot_quoted("envelope.dat") << " using 1:2 with lines lw 2 lc rgb '#c00000' title 'envelope'\n";
  folder.render_png(out.str(), path);
}

double peak_resident_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

}  // namespace qrl::internal
