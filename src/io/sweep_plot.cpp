#include "io/sweep_plot.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "qrl/error.hpp"
#include "solvers/sweep_table.hpp"

namespace qrl::internal {

namespace {

namespace fs = std::filesystem;

// A temporary folder that removes itself.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/qrl-plot-XXXXXX";
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    if (!::mkdtemp(name.data()))
      throw Error("cannot create a temporary folder for the plot (" + pattern + "): " + std::strerror(errno));
    path_ = name.data();
  }
  ~TemporaryFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// gnuplot single-quoted string: a quote is doubled.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// gnuplot double-quoted string (enhanced text): escape \ and ".
std::string dquoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

int run_gnuplot(const fs::path& script, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(std::string("cannot start gnuplot: fork: ") + std::strerror(errno));
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    const std::string s = script.string();
    char* argv[] = {const_cast<char*>("gnuplot"), const_cast<char*>(s.c_str()), nullptr};
    ::execvp("gnuplot", argv);
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error(std::string("waiting for gnuplot: ") + std::strerror(errno));
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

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

void plot_sweep_png(const std::string& path, const SweepResult& result, const SweepPlot& plot) {
  if (plot.x != "value") sweep_quantity(SweepPoint{}, plot.x);  // throws for unknown names
  sweep_quantity(SweepPoint{}, plot.y);
  if (!plot.y2.empty()) sweep_quantity(SweepPoint{}, plot.y2);
  const bool spring_count = [](const std::string& q) {
    return q == "bonds_per_particle" || q == "angles_per_particle";
  }(plot.y);

  TemporaryFolder tmp;
  const fs::path data = tmp.path() / "data.txt";
  const fs::path script = tmp.path() / "plot.gp";
  const fs::path png = tmp.path() / "plot.png";
  const fs::path log = tmp.path() / "gnuplot.log";

  // Block 0: stable points (x, mean, sem) of y; block 1: y2 at every point that has it.
  int stable = 0;
  {
    std::ofstream out(data);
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
        if (std::isfinite(s.mean))
          out << fmt::format("{:.12g} {:.12g} {:.12g}\n", x_of(p, plot.x), s.mean, s.sem);
      }
    out << "0 nan nan\n";  // a block gnuplot can read even when empty
    if (!out) throw Error("cannot write the plot data in " + tmp.path().string());
  }
  if (stable == 0) throw Error("nothing to plot: no point of the sweep is stable");

  const std::string x_name = plot.x == "value" ? sweep_parameter_name(result.parameter) : plot.x;
  std::ostringstream gp;
  gp << "set terminal pngcairo enhanced size " << plot.width << "," << plot.height
     << " font 'DejaVu Sans,12'\n";
  gp << "set output " << quoted(png.string()) << "\n";
  gp << "set datafile missing 'nan'\n";
  gp << "set title " << dquoted(plot.title.empty() ? default_title(result) : plot.title)
     << " font ',11'\n";
  gp << "set xlabel " << dquoted(plot_label(x_name)) << " offset 0,0.3\n";
  gp << "set ylabel " << dquoted(plot_label(plot.y)) << "\n";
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
    gp << "set xrange [" << plot.xrange << "]\n";
  }
  if (!plot.yrange.empty()) gp << "set yrange [" << plot.yrange << "]\n";
  if (!plot.y2.empty())
    gp << "set y2label " << dquoted(plot_label(plot.y2)) << "\nset ytics nomirror\nset y2tics\n";
  // A dashed line at each point where the lattice stops being stable.
  for (size_t i = 1; i < result.points.size(); ++i) {
    const auto& a = result.points[i - 1];
    const auto& b = result.points[i];
    if (a.status == PointStatus::stable && b.status != PointStatus::stable) {
      const double x = x_of(b, plot.x);
      if (!std::isfinite(x)) continue;
      gp << fmt::format("set arrow from {0:.12g}, graph 0 to {0:.12g}, graph 1 nohead dt 2 lw 2 lc rgb '#c00000'\n", x);
      // The label on the side of the line with more room.
      const bool left = x > 0.5 * (lo + hi);
      gp << fmt::format("set label {} at {:.12g}, graph 0.06 {} textcolor rgb '#c00000'\n",
                        dquoted(std::string(point_status_name(b.status)) + " from " +
                                shortest_text(b.value)),
                        x, left ? "right offset -0.5,0" : "left offset 0.5,0");
    }
  }
  const int n = result.realizations;
  gp << "plot " << quoted(data.string()) << " index 0 using 1:2:3 with yerrorlines pt 7 ps 0.9 lw 2 lc rgb '#1f4e9c' title "
     << dquoted(plot_label(plot.y).substr(0, plot_label(plot.y).find(" =")) +
                fmt::format(", mean ± standard error ({} realizations)", n));
  for (double h : plot.hlines)
    gp << ", \\\n  " << fmt::format("{:.12g}", h) << " with lines dt 3 lw 1.5 lc rgb 'black' title "
       << dquoted(symbol(plot.y) + " = " + fmt::format("{:.12g}", h));
  if (!plot.y2.empty())
    gp << ", \\\n  " << quoted(data.string())
       << " index 1 using 1:2 axes x1y2 with linespoints pt 6 ps 0.7 lw 1 dt 4 lc rgb '#2e8b57' title "
       << dquoted(plot_label(plot.y2) + " (right axis)");
  gp << "\nset output\n";
  {
    std::ofstream out(script);
    out << gp.str();
    if (!out) throw Error("cannot write the gnuplot script in " + tmp.path().string());
  }
  const int rc = run_gnuplot(script, log);
  if (rc == 127) throw Error("cannot run gnuplot (is it installed and on PATH?)");
  if (rc != 0 || !fs::exists(png) || fs::file_size(png) == 0)
    throw Error("gnuplot failed (exit " + std::to_string(rc) + "): " + slurp(log));
  const std::string bytes = slurp(png);
  write_file_atomically(path, [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

}  // namespace qrl::internal
