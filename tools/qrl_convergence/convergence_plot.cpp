#include "qrl_convergence/convergence_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "qrl_convergence/convergence_table.hpp"
#include "app/gnuplot.hpp"

namespace qrl::internal {

namespace {

// The plotted series, one per method in order of first appearance: static CG per
// preconditioner (the reference row left out), every dynamic variant, nonlinear. The CHOLMOD or
// CG reference is drawn as a vertical line instead (its error against itself is zero).
void plot_series(const std::vector<ConvergenceRow>& rows, std::vector<std::string>& names,
                 std::vector<std::vector<const ConvergenceRow*>>& series) {
  std::vector<std::string> methods;
  for (const auto& r : rows)
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) methods.push_back(r.method);
  for (const auto& m : methods) {
    if (m == "static-cholmod") continue;
    std::vector<const ConvergenceRow*> s;
    bool any_value = false, failed = false;
    for (const auto& r : rows) {
      if (r.method != m || r.is_reference) continue;
      if (r.detail.rfind("failed", 0) == 0) failed = true;
      if (std::isnan(r.wall)) continue;
      s.push_back(&r);
      if (!std::isnan(r.max_err)) any_value = true;
    }
    if (s.empty()) continue;
    std::string name = m;
    if (m.rfind("static-cg-", 0) == 0)
      name = fmt::format("static CG, {} ({} ... {})", m.substr(10), s.front()->setting, s.back()->setting);
    else if (m == "nonlinear")
      name = "nonlinear (Ceres, defaults)";
    if (failed) name += any_value ? " (failed at the end)" : ": failed, no value";
    names.push_back(name);
    series.push_back(s);
  }
}

}  // namespace

void plot_convergence_png(const std::string& png, const std::vector<ConvergenceRow>& rows,
                          double reference_wall, const std::string& reference_label,
                          const std::string& title) {
  std::vector<std::string> series_names;
  std::vector<std::vector<const ConvergenceRow*>> series;
  plot_series(rows, series_names, series);
  GnuplotFolder folder;
  const std::string data = "series.dat";
  {
    std::ostringstream out;
    for (size_t s = 0; s < series.size(); ++s) {
      out << "# series " << s << "\n";
      for (const ConvergenceRow* r : series[s]) {
        // log scale: a zero error (a value equal to the reference) cannot be drawn.
        if (r->max_err > 0 && r->wall > 0)
          out << fmt::format("{:.9e} {:.9e}\n", r->wall, r->max_err);
        else
          out << fmt::format("{:.9e} NaN\n", r->wall);
      }
      out << "\n\n";
    }
    folder.write(data, out.str());
  }
  std::ostringstream out;
  out << "set terminal pngcairo size 1100,750 enhanced font 'sans,11'\n"
      << "set output " << gnuplot_quoted(GnuplotFolder::kImage) << "\n"
      << "set logscale xy\n"
      << "set format x '10^{%L}'\nset format y '10^{%L}'\n"
      << "set xlabel 'wall time (s)'\n"
      << "set ylabel 'max relative error of C11, C12, C44 vs reference'\n"
      << "set title " << gnuplot_quoted(title) << " noenhanced\n"
      << "set grid xtics ytics mxtics mytics lc rgb '#dddddd'\n"
      << "set key bmargin center horizontal maxcols 2 noenhanced\n"
      << "set yrange [1e-16:10]\n"
      << "set arrow from graph 0, first 1e-6 to graph 1, first 1e-6 nohead dt 3 lc rgb 'gray30'\n"
      << "set label '1e-6' at graph 0.005, first 1.6e-6 tc rgb 'gray30'\n"
      << "set arrow from graph 0, first 1e-10 to graph 1, first 1e-10 nohead dt 3 lc rgb 'gray30'\n"
      << "set label '1e-10' at graph 0.005, first 1.6e-10 tc rgb 'gray30'\n";
  if (reference_wall > 0 && std::isfinite(reference_wall))
    out << fmt::format("set arrow from {:.9e}, graph 0 to {:.9e}, graph 1 nohead dt 2 lc rgb 'black'\n",
                       reference_wall, reference_wall)
        << "set label " << gnuplot_quoted(reference_label)
        << fmt::format(" at {:.9e}, graph 0.03 rotate by 90 left offset -0.8,0 noenhanced\n", reference_wall);
  out << "plot ";
  for (size_t s = 0; s < series.size(); ++s) {
    const char* style = series_names[s].rfind("static", 0) == 0 ? "linespoints pt 7 ps 0.9 lw 2"
                        : series[s].size() == 1                 ? "points pt 5 ps 1.8"
                                                                : "lines lw 2";
    out << (s == 0 ? "" : ", ") << gnuplot_quoted(data) << " index " << s << " using 1:2 with "
        << style << " title " << gnuplot_quoted(series_names[s]);
  }
  out << "\n";
  folder.render_png(out.str(), png);
}

void plot_convergence_png(const std::string& path, const ConvergenceStudy& study) {
  const ConvergenceRow& reference = study.rows.front();
  plot_convergence_png(path, study.rows, reference.wall,
                       fmt::format("reference: {} ({:.2f} s)", convergence_reference_text(study.options),
                                   reference.wall),
                       convergence_title(study));
}

void replot_convergence_csv(const std::string& csv, const std::string& path) {
  const ConvergenceTable table = read_convergence_csv(csv);
  const ConvergenceRow* ref = nullptr;
  for (const auto& r : table.rows)
    if (r.is_reference && ref == nullptr) ref = &r;
  // The reference's name is the end of the title ("...; reference: static CHOLMOD").
  const size_t at = table.title.find("reference: ");
  const std::string reference_text = at == std::string::npos ? "reference" : table.title.substr(at + 11);
  plot_convergence_png(path, table.rows, ref ? ref->wall : 0.0,
                       fmt::format("reference: {} ({:.2f} s)", reference_text,
                                   ref ? ref->wall : std::numeric_limits<double>::quiet_NaN()),
                       table.title);
}

}  // namespace qrl::internal
