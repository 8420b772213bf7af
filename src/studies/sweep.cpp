#include "qrl/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "common/enum_names.hpp"
#include "common/text.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "studies/crossings.hpp"

namespace qrl {

namespace {

using internal::Clock;
using internal::seconds_since;

void set_parameter(QrlParameters& p, SweepParameter which, double v) {
  switch (which) {
    case SweepParameter::kdev: p.kdev = v; break;
    case SweepParameter::cphi0: p.c_phi0 = v; break;
    case SweepParameter::lmin: p.L_min = v; break;
    case SweepParameter::acut:
      p.a_cut = v;
      if (p.c_phi0 == 0.0 && p.L_min > v) p.L_min = v;
      break;
  }
}

std::string join_distinct(const std::vector<std::string>& values) {
  std::vector<std::string> seen;
  for (const auto& v : values)
    if (std::find(seen.begin(), seen.end(), v) == seen.end()) seen.push_back(v);
  std::string out;
  for (const auto& v : seen) out += (out.empty() ? "" : "+") + v;
  return out;
}

}  // namespace

QrlParameters with_sweep_value(QrlParameters lattice, SweepParameter parameter, double value) {
  set_parameter(lattice, parameter, value);
  return lattice;
}

SweepLatticeSpan sweep_lattice_span(const QrlParameters& base, SweepParameter parameter,
                                    const std::vector<double>& values) {
  SweepLatticeSpan span{base.a_cut, base.c_phi0 != 0.0};
  if (parameter == SweepParameter::acut && !values.empty())
    span.smallest_acut = *std::min_element(values.begin(), values.end());
  if (parameter == SweepParameter::cphi0)
    span.angle_springs = std::any_of(values.begin(), values.end(), [](double v) { return v != 0.0; });
  return span;
}

namespace {

const std::pair<SweepParameter, const char*> kParameters[] = {{SweepParameter::kdev, "kdev"},
                                                                {SweepParameter::cphi0, "cphi0"},
                                                                {SweepParameter::lmin, "lmin"},
                                                                {SweepParameter::acut, "acut"}};
const std::pair<PointStatus, const char*> kStatuses[] = {
    {PointStatus::stable, "stable"}, {PointStatus::unstable, "unstable"}, {PointStatus::failed, "failed"}};

std::string point_label(SweepParameter p, double v) {
  return std::string(to_string(p)) + " = " + internal::shortest_text(v);
}

}  // namespace

const char* to_string(SweepParameter value) { return internal::name_of(kParameters, value); }
bool from_string(const std::string& text, SweepParameter* value) { return internal::value_of(kParameters, text, value); }
template <>
std::vector<std::string> names_of<SweepParameter>() { return internal::names_in(kParameters); }

SweepParameter parse_sweep_parameter(const std::string& name) {
  SweepParameter p = SweepParameter::kdev;
  if (!from_string(name, &p))
    throw InvalidInput("parameter " + internal::quoted_text(name) +
                       " cannot be swept: allowed are kdev, cphi0, lmin, acut");
  return p;
}

const char* to_string(PointStatus value) { return internal::name_of(kStatuses, value); }
bool from_string(const std::string& text, PointStatus* value) { return internal::value_of(kStatuses, text, value); }

std::vector<double> sweep_range(double start, double stop, double step) {
  if (!std::isfinite(start) || !std::isfinite(stop) || !std::isfinite(step))
    throw InvalidInput("range: start, stop and step must be finite numbers");
  if (step == 0.0) throw InvalidInput("range: step must not be 0");
  if (start != stop && (stop - start) * step < 0)
    throw InvalidInput("range: step " + internal::shortest_text(step) +
                       " does not lead from " + internal::shortest_text(start) + " to " +
                       internal::shortest_text(stop) + " (its sign must be that of stop - start)");
  const double count = std::floor((stop - start) / step + 1e-9);
  if (count > 100000) throw InvalidInput("range: more than 100000 values");
  std::vector<double> values;
  for (long i = 0; i <= static_cast<long>(count); ++i) {
    const double v = start + static_cast<double>(i) * step;
    values.push_back(std::round(v * 1e12) / 1e12);  // 0.1·3 → 0.3, not 0.30000000000000004
  }
  return values;
}

std::vector<double> merge_sweep_values(const std::vector<double>& range,
                                       const std::vector<double>& extra) {
  const bool descending = range.size() >= 2 && range[1] < range[0];
  std::vector<double> all = range;
  all.insert(all.end(), extra.begin(), extra.end());
  for (double v : all)
    if (!std::isfinite(v)) throw InvalidInput("sweep values must be finite numbers");
  std::sort(all.begin(), all.end());
  std::vector<double> out;
  for (double v : all)
    if (out.empty() || std::abs(v - out.back()) > 1e-12) out.push_back(v);
  if (descending) std::reverse(out.begin(), out.end());
  return out;
}

const std::vector<std::string>& sweep_quantities() {
  static const std::vector<std::string> names = {"C11", "C12", "C44", "eta", "nu", "E", "A_U",
                                                 "bonds_per_particle", "angles_per_particle"};
  return names;
}

const Statistic& sweep_quantity(const SweepPoint& p, const std::string& name) {
  if (name == "C11") return p.C11;
  if (name == "C12") return p.C12;
  if (name == "C44") return p.C44;
  if (name == "eta") return p.eta;
  if (name == "nu") return p.nu;
  if (name == "E") return p.E;
  if (name == "A_U") return p.A_U;
  if (name == "bonds_per_particle") return p.bonds_per_particle;
  if (name == "angles_per_particle") return p.angles_per_particle;
  std::string allowed;
  for (const auto& n : sweep_quantities()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw InvalidInput("quantity '" + name + "' is not known: allowed are " + allowed);
}

bool SweepOptions::is_valid(std::string* why) const {
  auto refuse = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (values.empty()) return refuse("the sweep has no values");
  if (values.size() >= 2) {
    const bool up = values[1] > values[0];
    for (size_t i = 1; i < values.size(); ++i)
      if (up ? !(values[i] > values[i - 1]) : !(values[i] < values[i - 1]))
        return refuse("sweep values must be strictly monotone (" + internal::shortest_text(values[i - 1]) +
                      " then " + internal::shortest_text(values[i]) + ")");
  }
  if (ensemble.realizations < 1)
    return refuse("realizations = " + std::to_string(ensemble.realizations) +
                  " is out of range: allowed is an integer >= 1");
  if (ensemble.threads < 0)
    return refuse("threads = " + std::to_string(ensemble.threads) + " is out of range: allowed is >= 0 (0: all cores)");
  return ensemble.solver.is_valid(why);
}

namespace {

// A stable point's statistics over its realizations.
void summarize_point(EnsembleResult& r, SweepPoint& point) {
  std::vector<double> c11, c12, c44, eta, nu, E, au, bonds, angles;
  std::vector<std::string> solvers, stabilities;
  for (const auto& one : r.realizations) {
    c11.push_back(one.moduli.C11);
    c12.push_back(one.moduli.C12);
    c44.push_back(one.moduli.C44);
    eta.push_back(one.moduli.eta);
    nu.push_back(one.moduli.nu);
    E.push_back(one.moduli.E);
    au.push_back(one.moduli.A_U);
    bonds.push_back(static_cast<double>(one.bonds) / one.particles);
    angles.push_back(static_cast<double>(one.angles) / one.particles);
    solvers.push_back(one.stiffness.diagnostics.solver);
    stabilities.push_back(to_string(one.stiffness.diagnostics.stability));
  }
  point.C11 = summarize(c11);
  point.C12 = summarize(c12);
  point.C44 = summarize(c44);
  point.eta = summarize(eta);
  point.nu = summarize(nu);
  point.E = summarize(E);
  point.A_U = summarize(au);
  point.bonds_per_particle = summarize(bonds);
  point.angles_per_particle = summarize(angles);
  point.counted_realizations = static_cast<int>(r.realizations.size());
  point.solver = join_distinct(solvers);
  point.stability = join_distinct(stabilities);
  point.realizations = std::move(r.realizations);
}

// The point's one-line report for the progress callback.
std::string point_line(const std::string& label, const SweepPoint& point) {
  char line[512];
  if (point.status == PointStatus::stable)
    std::snprintf(line, sizeof line,
                  "%s: eta %.5f +- %.5f, nu %.5f +- %.5f, E %.5g; %.2f angle springs per "
                  "particle; %s, %s; %.1f s",
                  label.c_str(), point.eta.mean, point.eta.sem, point.nu.mean, point.nu.sem, point.E.mean,
                  point.angles_per_particle.mean, point.solver.c_str(), point.stability.c_str(), point.wall_seconds);
  else
    std::snprintf(line, sizeof line, "%s: %s (%.1f s): %s", label.c_str(), to_string(point.status),
                  point.wall_seconds, point.message.c_str());
  return line;
}

// One point: its ensemble, or why it is not stable (with the spring counts of realization 0,
// which still tell where the point lies, e.g. angle springs per particle).
SweepPoint solve_point(const SweepOptions& options, double value, const QrlParameters& lattice,
                       const std::string& label) {
  const auto t0 = Clock::now();
  SweepPoint point;
  point.value = value;
  point.lattice = lattice;
  EnsembleOptions ensemble = options.ensemble;
  ensemble.lattice = lattice;
  if (options.ensemble.progress) {
    const auto& inner = options.ensemble.progress;
    ensemble.progress = [&inner, label](const std::string& line) { inner(label + ": " + line); };
  }
  try {
    EnsembleResult r = run_ensemble(ensemble);
    summarize_point(r, point);
  } catch (const UnstableLattice& e) {
    point.status = PointStatus::unstable;
    point.message = e.what();
  } catch (const SolverFailure& e) {
    point.status = PointStatus::failed;
    point.message = e.what();
  }
  if (point.status != PointStatus::stable) {
    const Network network = make_quasi_random_network(lattice, 0, options.ensemble.solver.interrupt);
    const double n = network.particle_count();
    point.bonds_per_particle = summarize({static_cast<double>(network.bonds().size()) / n});
    point.angles_per_particle = summarize({static_cast<double>(network.angles().size()) / n});
    point.counted_realizations = 1;
  }
  point.wall_seconds = seconds_since(t0);
  return point;
}

}  // namespace

SweepResult run_sweep(const SweepOptions& options) {
  const auto start = Clock::now();
  std::string why;
  if (!options.is_valid(&why)) throw InvalidInput(why);
  const auto& values = options.values;

  SweepResult result;
  result.parameter = options.parameter;
  result.base = options.ensemble.lattice;
  result.realizations = options.ensemble.realizations;
  result.components = options.ensemble.solver.components;
  result.solver = options.ensemble.solver.solver;
  // Every lattice is checked before anything is solved.
  std::vector<QrlParameters> lattices;
  for (double v : values) {
    QrlParameters p = options.ensemble.lattice;
    set_parameter(p, options.parameter, v);
    try {
      validate(p);
    } catch (const InvalidInput& e) {
      throw InvalidInput("at " + point_label(options.parameter, v) + ": " + e.what());
    }
    lattices.push_back(p);
  }

  for (size_t i = 0; i < values.size(); ++i) {
    const std::string label = point_label(options.parameter, values[i]);
    if (options.progress)
      options.progress("point " + std::to_string(i + 1) + "/" + std::to_string(values.size()) + ": " + label);
    SweepPoint point = solve_point(options, values[i], lattices[i], label);
    if (options.progress) options.progress(point_line(label, point));
    const bool stop = point.status != PointStatus::stable && options.stop_on_unstable;
    result.points.push_back(std::move(point));
    if (stop) break;
  }
  result.wall_seconds = seconds_since(start);
  return result;
}

}  // namespace qrl

namespace qrl::internal {

namespace {

// The crossing of y(x) with level between consecutive points i, i+1 (linear), if there is one.
bool crossing_between(double x1, double y1, double x2, double y2, double level, double& x, double& t) {
  if (!std::isfinite(y1) || !std::isfinite(y2)) return false;
  const double a = y1 - level, b = y2 - level;
  if (a == 0 && b == 0) return false;
  if (!((a <= 0 && b >= 0) || (a >= 0 && b <= 0))) return false;
  t = a / (a - b);
  x = x1 + t * (x2 - x1);
  return true;
}

}  // namespace

std::vector<Crossing> find_crossings(const SweepResult& result, const std::string& quantity,
                                     double level) {
  std::vector<Crossing> crossings;
  const auto& pts = result.points;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    if (pts[i].status != PointStatus::stable || pts[i + 1].status != PointStatus::stable) continue;
    const Statistic& s1 = sweep_quantity(pts[i], quantity);
    const Statistic& s2 = sweep_quantity(pts[i + 1], quantity);
    double x = 0, t = 0;
    if (!crossing_between(pts[i].value, s1.mean, pts[i + 1].value, s2.mean, level, x, t)) continue;
    // A mean exactly at the level is reported once, by the pair that ends there.
    if (!crossings.empty() && crossings.back().x == x) continue;
    Crossing c;
    c.x = x;
    c.x1 = pts[i].value;
    c.x2 = pts[i + 1].value;
    c.y1 = s1.mean;
    c.y2 = s2.mean;
    const double slope = (c.y2 - c.y1) / (c.x2 - c.x1);
    c.sigma = std::sqrt(std::pow((1 - t) * s1.sem, 2) + std::pow(t * s2.sem, 2)) / std::abs(slope);
    c.per_realization_mean = c.per_realization_sem = c.per_realization_std =
        std::numeric_limits<double>::quiet_NaN();
    crossings.push_back(c);
  }
  // Each realization's own curve: its crossing nearest to the mean curve's.
  const int n = result.points.empty() ? 0 : static_cast<int>(result.points.front().realizations.size());
  if (n == 0) return crossings;
  auto value_of = [&](const RealizationResult& r) {
    for (const auto& nv : named_values(r.moduli))
      if (quantity == nv.name) return nv.value;
    if (quantity == "bonds_per_particle") return static_cast<double>(r.bonds) / r.particles;
    if (quantity == "angles_per_particle") return static_cast<double>(r.angles) / r.particles;
    return std::numeric_limits<double>::quiet_NaN();
  };
  for (auto& c : crossings) {
    std::vector<double> xs;
    for (int r = 0; r < n; ++r) {
      double best = std::numeric_limits<double>::quiet_NaN();
      for (size_t i = 0; i + 1 < pts.size(); ++i) {
        if (pts[i].realizations.size() != static_cast<size_t>(n) ||
            pts[i + 1].realizations.size() != static_cast<size_t>(n))
          continue;
        double x = 0, t = 0;
        if (crossing_between(pts[i].value, value_of(pts[i].realizations[r]), pts[i + 1].value,
                             value_of(pts[i + 1].realizations[r]), level, x, t) &&
            (std::isnan(best) || std::abs(x - c.x) < std::abs(best - c.x)))
          best = x;
      }
      if (!std::isnan(best)) xs.push_back(best);
    }
    c.realizations_crossing = static_cast<int>(xs.size());
    if (!xs.empty()) {
      const Statistic s = summarize(xs);
      c.per_realization_mean = s.mean;
      c.per_realization_sem = s.sem;
      c.per_realization_std = s.std;
    }
  }
  return crossings;
}

}  // namespace qrl::internal
