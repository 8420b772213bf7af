#include "qrl_strength/strength_report.hpp"

#include <fmt/format.h>

#include <sstream>

#include "app/gnuplot.hpp"
#include "parallel/ranks.hpp"
#include "qrl/fracture.hpp"

namespace qrl::internal {

void write_strength_csv(std::ostream& out, const StrengthStudy& s) {
  out << "direction,label,mx,my,mz,realization,strength,strain_at_peak,breaks_to_peak,"
         "breaks_to_failure,initial_modulus,rattlers,stop_reason,breaks,failed,seconds\n";
  for (const StrengthRun& r : s.runs) {
    const StrengthDirection& d = s.directions[static_cast<size_t>(r.direction)];
    out << fmt::format("{},{},{:.17g},{:.17g},{:.17g},{},{:.17g},{:.17g},{},{},{:.17g},{},{},{},{},{:.3f}\n",
                       r.direction, d.label, d.m.x(), d.m.y(), d.m.z(), r.realization, r.strength,
                       r.strain_at_peak, r.breaks_to_peak,
                       r.failed ? std::to_string(r.breaks_to_failure) : std::string(), r.initial_modulus,
                       r.rattlers, to_string(r.stop_reason), r.breaks, r.failed ? "true" : "false", r.seconds);
  }
}

nlohmann::json strength_json(const StrengthStudy& s) {
  const auto& o = s.options;
  nlohmann::json j;
  j["lattice"] = {{"cells", o.lattice.cells}, {"kdev", o.lattice.kdev}, {"acut", o.lattice.a_cut},
                  {"cL", o.lattice.c_L},      {"d", o.lattice.d},       {"cphi0", o.lattice.c_phi0},
                  {"lmin", o.lattice.L_min},  {"seed", o.lattice.seed}};
  j["realizations"] = o.realizations;
  j["ranks"] = rank_count();  // the MPI ranks the study was spread over (issue 17)
  j["model"] = {{"break_strain", o.fracture.break_strain},
                {"load", to_string(o.fracture.load)},
                {"stop_fraction", o.fracture.stop_fraction},
                {"stop_at", to_string(o.fracture.stop_rule)},
                {"peak_rule", {{"modulus_fraction", o.fracture.peak_modulus_fraction},
                               {"stress_fraction", o.fracture.peak_stress_fraction},
                               {"window", o.fracture.peak_window}}},
                {"strength", "the largest stress along m over the events (sequentially linear)"}};
  nlohmann::json directions = nlohmann::json::array();
  for (size_t d = 0; d < s.directions.size(); ++d)
    directions.push_back({{"label", s.directions[d].label},
                          {"m", {s.directions[d].m.x(), s.directions[d].m.y(), s.directions[d].m.z()}},
                          {"strength_mean", s.by_direction[d].mean},
                          {"strength_sem", s.by_direction[d].sem},
                          {"modulus_mean", s.modulus_by_direction[d].mean}});
  j["directions"] = directions;
  // How the runs ended: the count per stop reason, and how many failed (qrl::fracture_failed).
  nlohmann::json reasons = nlohmann::json::object();
  long failed = 0;
  for (const StrengthRun& r : s.runs) {
    reasons[to_string(r.stop_reason)] = reasons.value(to_string(r.stop_reason), 0L) + 1;
    failed += r.failed ? 1 : 0;
  }
  j["stops"] = {{"runs", s.runs.size()}, {"failed", failed}, {"stop_reasons", reasons}};
  j["spread"] = {{"max_over_min_of_means", s.max_over_min},
                 {"cv_of_means", s.cv},
                 {"max_over_min_per_realization", {{"mean", s.realization_max_over_min.mean}, {"sem", s.realization_max_over_min.sem}}},
                 {"cv_per_realization", {{"mean", s.realization_cv.mean}, {"sem", s.realization_cv.sem}}}};
  j["wall_s"] = s.wall_seconds;
  return j;
}

void print_strength_table(std::ostream& out, const StrengthStudy& s) {
  out << fmt::format("{:<10} {:>26} {:>14} {:>14} {:>12}\n", "direction", "m", "strength", "sem", "modulus");
  for (size_t d = 0; d < s.directions.size(); ++d) {
    const auto& m = s.directions[d].m;
    out << fmt::format("{:<10} {:>8.4f},{:>8.4f},{:>8.4f} {:>14.6g} {:>14.3g} {:>12.6g}\n", s.directions[d].label,
                       m.x(), m.y(), m.z(), s.by_direction[d].mean, s.by_direction[d].sem,
                       s.modulus_by_direction[d].mean);
  }
  out << fmt::format("spread of the mean strength over directions: max/min {:.4f}, CV {:.4f}\n", s.max_over_min, s.cv);
  out << fmt::format("within one realization (mean +- sem over {}): max/min {:.4f} +- {:.4f}, CV {:.4f} +- {:.4f}\n",
                     s.options.realizations, s.realization_max_over_min.mean, s.realization_max_over_min.sem,
                     s.realization_cv.mean, s.realization_cv.sem);
}

void plot_strength_png(const std::string& path, const StrengthStudy& s, const std::string& title) {
  GnuplotFolder folder;
  std::ostringstream data;
  for (size_t d = 0; d < s.directions.size(); ++d)
    data << fmt::format("{} {:.9e} {:.9e}\n", d, s.by_direction[d].mean, s.by_direction[d].sem);
  folder.write("strength.dat", data.str());
  std::ostringstream out;
  out << "set terminal pngcairo size 1000,600 enhanced font 'sans,11'\n"
      << "set output " << gnuplot_quoted(GnuplotFolder::kImage) << "\n"
      << "set xlabel 'direction (0-2: <100>, 3-8: <110>, 9-12: <111>, then random)'\n"
      << "set ylabel 'strength (max stress along m), mean +- sem'\n"
      << "set title " << gnuplot_quoted(title) << " noenhanced\n"
      << "set grid lc rgb '#dddddd'\nset key off\nset xrange [-0.5:" << s.directions.size() - 0.5 << "]\n"
      << "plot " << gnuplot_quoted("strength.dat") << " using 1:2:3 with yerrorbars pt 7 ps 1 lw 1.5\n";
  folder.render_png(out.str(), path);
}

}  // namespace qrl::internal
