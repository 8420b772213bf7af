#include "qrl_sweep/sweep_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include <fmt/format.h>

#include "app/cli_numbers.hpp"
#include "app/gnuplot.hpp"
#include "qrl/error.hpp"
#include "common/text.hpp"

namespace qrl::internal {

std::string plot_range(const std::string& flag, const std::string& text) {
  if (text.empty()) return "";
  const auto parts = split_list(text, ':');
  if (parts.size() != 2) throw InvalidInput(flag + " = '" + text + "' is not LO:HI: allowed is two finite numbers");
  const double lo = parse_real(flag, parts[0], "LO:HI, two finite numbers");
  const double hi = parse_real(flag, parts[1], "LO:HI, two finite numbers");
  if (!(lo < hi)) throw InvalidInput(flag + " = '" + text + "': LO must be below HI");
  return fmt::format("{:.12g}:{:.12g}", lo, hi);
}

namespace {

double x_of(const SweepPoint& p, const std::string& x) {
  return x == "value" ? p.value : sweep_quantity(p, x).mean;
}

std::string default_title(const SweepResult& r) {
  const auto& b = r.base;
  std::vector<std::string> parts;
  parts.push_back(fmt::format("N = {}", b.cells));
  parts.push_back(fmt::format("{} realizations", r.realizations));
  if (r.parameter != SweepParameter::kdev) parts.push_back("k_{dev} = " + shortest_text(b.kdev));
  if (r.parameter != SweepParameter::acut) parts.push_back("a_{cut} = " + shortest_text(b.a_cut) + " d");
  const bool angles = r.parameter == SweepParameter::cphi0 || b.c_phi0 != 0;
  if (r.parameter != SweepParameter::cphi0)
    parts.push_back(b.c_phi0 == 0 ? std::string("no angle springs")
                                  : "c_{φ0} = " + shortest_text(b.c_phi0) + " c_L d^2");
  if (r.parameter != SweepParameter::lmin && angles)
    parts.push_back("L_{min} = " + shortest_text(b.L_min) + " d");
  if (r.components == Components::cubic) parts.push_back("ε_{11}, ε_{12} columns");
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}

// "[LO:HI]" from "LO:HI", rewritten from the two numbers: the text itself never reaches gnuplot.
std::string range_text(const std::string& range) {
  const auto colon = range.find(':');
  const auto number = [&](const std::string& t) {
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v))
      throw InvalidInput("plot range '" + range + "' is not LO:HI: allowed is two finite numbers");
    return v;
  };
  if (colon == std::string::npos) number("");
  return fmt::format("[{:.12g}:{:.12g}]", number(range.substr(0, colon)), number(range.substr(colon + 1)));
}

// The short symbol of a quantity for legends.
std::string symbol(const std::string& q) {
  if (q == "eta") return "η";
  if (q == "nu") return "ν";
  if (q == "A_U") return "A^U";
  if (q == "C11" || q == "C12" || q == "C44") return "C_{" + q.substr(1) + "}";
  return q;
}

}  // namespace

std::string plot_label(const std::string& q) {
  if (q == "kdev") return "k_{dev}";
  if (q == "cphi0") return "c_{φ0} / (c_L d^2)";
  if (q == "lmin") return "L_{min} / d";
  if (q == "acut") return "a_{cut} / d";
  if (q == "eta") return "anisotropy η = 2C_{44} / (C_{11} − C_{12})";
  if (q == "nu") return "Poisson's ratio ν";
  if (q == "E") return "Young's modulus E / (c_L/d)";
  if (q == "C11" || q == "C12" || q == "C44")
    return "C_{" + q.substr(1) + "} / (c_L/d)";
  if (q == "A_U") return "universal anisotropy A^U";
  if (q == "bonds_per_particle") return "bonds per particle";
  if (q == "angles_per_particle") return "angle springs per particle";
  return q;
}

namespace {

// The data file: block 0 the points of y (x, mean, sem: stable ones, or all for a spring count),
// block 1 y2 at every point that has it. Returns how many points block 0 has.
int write_sweep_data(GnuplotFolder& folder, const std::string& data, const SweepResult& result,
                     const SweepPlot& plot, bool spring_count) {
  int stable = 0;
  std::ostringstream out;
  for (const auto& p : result.points) {
    if (p.status != PointStatus::stable && !spring_count) continue;
    const Statistic& s = sweep_quantity(p, plot.y);
    out << fmt::format("{:.12g} {:.12g} {:.12g}\n", x_of(p, plot.x), s.mean, s.sem);
    ++stable;
  }
  out << "\n\n";
  if (!plot.y2.empty())
    for (const auto& p : result.points) {
      const Statistic& s = sweep_quantity(p, plot.y2);
      if (std::isfinite(s.mean)) out << fmt::format("{:.12g} {:.12g} {:.12g}\n", x_of(p, plot.x), s.mean, s.sem);
    }
  out << "0 nan nan\n";  // a block gnuplot can read even when empty
  folder.write(data, out.str());
  return stable;
}

// A quantity that no point measured (A_U with --components cubic: it needs the full C) is refused.
void require_measured(const SweepResult& result, const SweepPlot& plot) {
  for (const std::string* q : {&plot.y, &plot.y2}) {
    if (q->empty()) continue;
    bool measured = false;
    for (const auto& p : result.points) measured |= std::isfinite(sweep_quantity(p, *q).mean);
    if (!measured)
      throw InvalidInput(std::string(q == &plot.y ? "--plot-y " : "--plot-y2 ") + *q +
                         ": no point of the sweep measured it" +
                         (result.components == Components::cubic
                              ? " (--components cubic measures C11, C12, C44, eta, nu, E only; A_U needs the full C)"
                              : ""));
  }
}

// A dashed line at each point where the lattice stops being stable, labelled on the side of the
// line with more room (lo, hi: the plotted x range).
void write_instability_markers(std::ostream& gp, const SweepResult& result, const SweepPlot& plot, double lo,
                               double hi) {
  for (size_t i = 1; i < result.points.size(); ++i) {
    const auto& a = result.points[i - 1];
    const auto& b = result.points[i];
    if (a.status == PointStatus::stable && b.status != PointStatus::stable) {
      const double x = x_of(b, plot.x);
      if (!std::isfinite(x)) continue;
      gp << fmt::format("set arrow from {0:.12g}, graph 0 to {0:.12g}, graph 1 nohead dt 2 lw 2 lc rgb '#c00000'\n", x);
      const bool left = x > 0.5 * (lo + hi);
      gp << fmt::format("set label {} at {:.12g}, graph 0.06 {} textcolor rgb '#c00000'\n",
                        gnuplot_quoted(std::string(to_string(b.status)) + " from " + shortest_text(b.value)), x,
                        left ? "right offset -0.5,0" : "left offset 0.5,0");
    }
  }
}

// The plot command: y with error bars, the reference lines, y2 on the right axis.
void write_plot_command(std::ostream& gp, const std::string& data, const SweepResult& result, const SweepPlot& plot) {
  const int n = result.realizations;
  gp << "plot " << gnuplot_quoted(data) << " index 0 using 1:2:3 with yerrorlines pt 7 ps 0.9 lw 2 lc rgb '#1f4e9c' title "
     << gnuplot_quoted(plot_label(plot.y).substr(0, plot_label(plot.y).find(" =")) +
                fmt::format(", mean ± standard error ({} realizations)", n));
  for (double h : plot.hlines)
    gp << ", \\\n  " << fmt::format("{:.12g}", h) << " with lines dt 3 lw 1.5 lc rgb 'black' title "
       << gnuplot_quoted(symbol(plot.y) + " = " + fmt::format("{:.12g}", h));
  if (!plot.y2.empty())
    gp << ", \\\n  " << gnuplot_quoted(data)
       << " index 1 using 1:2 axes x1y2 with linespoints pt 6 ps 0.7 lw 1 dt 4 lc rgb '#2e8b57' title "
       << gnuplot_quoted(plot_label(plot.y2) + " (right axis)");
  gp << "\nset output\n";
}

}  // namespace

void plot_sweep_png(const std::string& path, const SweepResult& result, const SweepPlot& plot) {
  if (plot.x != "value") sweep_quantity(SweepPoint{}, plot.x);  // throws for unknown names
  sweep_quantity(SweepPoint{}, plot.y);
  if (!plot.y2.empty()) sweep_quantity(SweepPoint{}, plot.y2);
  const bool spring_count = plot.y == "bonds_per_particle" || plot.y == "angles_per_particle";
  GnuplotFolder folder;
  const std::string data = "data.txt";
  if (write_sweep_data(folder, data, result, plot, spring_count) == 0)
    throw Error("nothing to plot: no point of the sweep is stable");
  require_measured(result, plot);
  const std::string x_name = plot.x == "value" ? to_string(result.parameter) : plot.x;
  std::ostringstream gp;
  gp << "set terminal pngcairo enhanced size " << plot.width << "," << plot.height
     << " font 'DejaVu Sans,12'\n";
  gp << "set output " << gnuplot_quoted(GnuplotFolder::kImage) << "\n";
  gp << "set datafile missing 'nan'\n";
  // The user's title is plain text; the default one uses enhanced-text subscripts.
  gp << "set title " << gnuplot_quoted(plot.title.empty() ? default_title(result) : plot.title)
     << (plot.title.empty() ? "" : " noenhanced") << " font ',11'\n";
  gp << "set xlabel " << gnuplot_quoted(plot_label(x_name)) << " offset 0,0.3\n";
  gp << "set ylabel " << gnuplot_quoted(plot_label(plot.y)) << "\n";
  gp << "set grid\nset key below box\n";
  gp << "set offsets 0, 0, graph 0.05, graph 0.05\n";
  // Every plotted x (and the instability markers), 3% padding on each side.
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& p : result.points) {
    const double x = x_of(p, plot.x);
    if (std::isfinite(x)) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  if (plot.xrange.empty()) {
    const double pad = hi > lo ? 0.03 * (hi - lo) : 0.5 * std::max(std::abs(lo), 1.0);
    gp << fmt::format("set xrange [{:.12g}:{:.12g}]\n", lo - pad, hi + pad);
  } else {
    gp << "set xrange " << range_text(plot.xrange) << "\n";
  }
  if (!plot.yrange.empty()) gp << "set yrange " << range_text(plot.yrange) << "\n";
  if (!plot.y2.empty())
    gp << "set y2label " << gnuplot_quoted(plot_label(plot.y2)) << "\nset ytics nomirror\nset y2tics\n";
  write_instability_markers(gp, result, plot, lo, hi);
  write_plot_command(gp, data, result, plot);
  folder.render_png(gp.str(), path);
}

}  // namespace qrl::internal
