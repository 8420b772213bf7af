#include "qrl/calibration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "elasticity/root_finding.hpp"
#include "qrl/ensemble.hpp"
#include "common/text.hpp"
#include "qrl/error.hpp"


namespace qrl {

namespace {

using internal::Clock;
using internal::seconds_since;
using internal::shortest_text;


std::string fixed(double v, int digits = 5) { return internal::fixed(v, digits); }

class Calibrator {
 public:
  explicit Calibrator(const CalibrationOptions& o) : o_(o) {}

  // One ensemble solve (results cached by lattice, so the root finder's repeated ends are free).
  // Returned by value: later evaluations grow the list.
  CalibrationEvaluation evaluate(const std::string& stage, const QrlParameters& p) {
    const auto key = std::make_tuple(p.kdev, p.c_phi0, p.L_min);
    const auto found = cache_.find(key);
    if (found != cache_.end()) return result_.evaluations[found->second];
    const auto t0 = Clock::now();
    CalibrationEvaluation e;
    e.stage = stage;
    e.lattice = p;
    EnsembleOptions ensemble;
    ensemble.lattice = p;
    ensemble.realizations = o_.realizations;
    ensemble.solver = o_.solver;
    ensemble.threads = o_.threads;
    try {
      const EnsembleResult r = run_ensemble(ensemble);
      std::vector<double> eta, nu, E;
      std::string stability;
      for (const auto& one : r.realizations) {
        eta.push_back(one.moduli.eta);
        nu.push_back(one.moduli.nu);
        E.push_back(one.moduli.E);
        const std::string s = to_string(one.stiffness.diagnostics.stability);
        if (stability.find(s) == std::string::npos) stability += (stability.empty() ? "" : "+") + s;
      }
      e.eta = summarize(eta);
      e.nu = summarize(nu);
      e.E = summarize(E);
      e.stability = stability;
      e.angles_per_particle = static_cast<double>(r.realizations.front().angles) /
                              r.realizations.front().particles;
    } catch (const UnstableLattice& error) {
      e.stable = false;
      e.message = error.what();
    }
    e.seconds = seconds_since(t0);
    if (o_.progress) {
      std::string line = "evaluation " + std::to_string(result_.evaluations.size() + 1) + " (" +
                         stage + "): kdev " + shortest_text(p.kdev) + ", cphi0 " +
                         shortest_text(p.c_phi0) + ", lmin " + shortest_text(p.L_min) + ": ";
      if (e.stable)
        line += "nu " + fixed(e.nu.mean) + " +- " + fixed(e.nu.sem) + ", eta " + fixed(e.eta.mean) +
                " +- " + fixed(e.eta.sem) + " (" + e.stability + ")";
      else
        line += "unstable: " + e.message;
      char t[32];
      std::snprintf(t, sizeof t, "; %.1f s", e.seconds);
      o_.progress(line + t);
    }
    cache_[key] = result_.evaluations.size();
    result_.evaluations.push_back(std::move(e));
    return result_.evaluations.back();
  }

  CalibrationResult run() {
    const auto start = Clock::now();
    std::string why;
    if (!o_.is_valid(&why)) throw InvalidInput(why);
    QrlParameters base = o_.lattice;
    const double c_L = base.c_L;
    base.c_L = 1.0;  // solved at c_L = 1; C is linear in c_L
    base.c_phi0 = 0.0;
    base.L_min = base.a_cut;
    if (o_.find_kdev) base.kdev = find_kdev(base);

    const CalibrationEvaluation none = evaluate("nu0", base);
    if (!none.stable) throw UnstableLattice("the lattice without angle springs is unstable: " + none.message);
    result_.nu0 = none.nu.mean;
    const double nu0 = none.nu.mean;
    const double target = o_.target_nu;

    QrlParameters final_lattice = base;
    if (std::abs(nu0 - target) <= o_.nu_tolerance) {
      result_.branch = "none";
    } else if (target < nu0) {
      result_.branch = "cphi0";
      final_lattice = solve_cphi0(base);
    } else {
      result_.branch = "lmin";
      final_lattice = solve_lmin(base);
    }
    const CalibrationEvaluation at = evaluate("final", final_lattice);
    result_.E_unit = at.E.mean;
    final_lattice.c_L = o_.target_E > 0 ? o_.target_E / at.E.mean : c_L;
    result_.lattice = final_lattice;
    result_.realizations = o_.realizations;
    result_.eta = at.eta;
    result_.nu = at.nu;
    result_.E = at.E;
    result_.E.mean *= final_lattice.c_L;
    result_.E.std *= final_lattice.c_L;
    result_.E.sem *= final_lattice.c_L;
    result_.wall_seconds = seconds_since(start);
    return result_;
  }

 private:

  // The first k_dev (from below) with η = 1, without angle springs. η falls with k_dev to a shallow
  // minimum near 1 (k_dev ≈ 0.65–0.75) and rises again, so [kdev_lower, kdev_upper] may hold two
  // crossings or none: without a sign change at the ends, the minimum of η is located (golden
  // section); if it is below 1 the first crossing is found in [kdev_lower, minimum], otherwise the
  // minimum itself (the most isotropic k_dev) is used.
  double find_kdev(QrlParameters p) {
    auto eta_minus_one = [&](double kdev) {
      p.kdev = kdev;
      const CalibrationEvaluation e = evaluate("kdev", p);
      if (!e.stable) throw UnstableLattice("at kdev = " + shortest_text(kdev) + ": " + e.message);
      return e.eta.mean - 1.0;
    };
    double lower = o_.kdev_lower, upper = o_.kdev_upper;
    const double fa = eta_minus_one(lower);
    double fb = eta_minus_one(upper);
    if (fa < 0)
      throw InvalidInput("eta = " + fixed(fa + 1) + " < 1 already at the lower end of the k_dev bracket, " +
                         shortest_text(lower) + ": choose a lower --kdev-lower");
    if (fb > 0) {
      const auto m = internal::golden_minimum(eta_minus_one, lower, upper, 10 * o_.kdev_tolerance);
      if (m.f >= 0) {
        result_.kdev_rule = "minimum";
        return m.x;
      }
      upper = m.x;
      fb = m.f;
    }
    result_.kdev_rule = "crossing";
    internal::RootOptions r;
    r.x_tolerance = o_.kdev_tolerance;
    r.max_evaluations = o_.max_evaluations;
    const auto root = internal::brent_root(eta_minus_one, lower, upper, fa, fb, r);
    if (!root.converged) result_.converged = false;
    return root.x;
  }

  // ν at c_φ0 = cphi0_max, L_min = lmin_for_cphi0: the lower end of the reachable range.
  double nu_at_cphi0_max(const QrlParameters& base) {
    QrlParameters p = base;
    p.c_phi0 = o_.cphi0_max;
    p.L_min = o_.lmin_for_cphi0;
    const CalibrationEvaluation e = evaluate("cphi0", p);
    if (!e.stable) throw UnstableLattice("at cphi0 = " + shortest_text(p.c_phi0) + ": " + e.message);
    return e.nu.mean;
  }

  // Steps L_min down from a_cut until ν exceeds `target` (returns true and the bracket) or the
  // lattice turns unstable (the limit is then located by bisection) or lmin_lowest is passed.
  // `stable_low` is the lowest stable L_min seen; `nu_max` its ν.
  bool scan_lmin(const QrlParameters& base, double target, double& lo, double& hi,
                 double& stable_low, double& nu_max, std::string& why) {
    QrlParameters p = base;
    p.c_phi0 = o_.cphi0_for_lmin;
    double previous = base.a_cut;  // ν(a_cut) = ν0: no angle springs
    nu_max = result_.nu0;
    stable_low = base.a_cut;
    for (int k = 1;; ++k) {
      // Rounded: 1.8, not 1.7999999999999998 (the printed and the solved value are the same).
      const double L = std::max(o_.lmin_lowest, std::round((base.a_cut - k * o_.lmin_step) * 1e9) / 1e9);
      p.L_min = L;
      const CalibrationEvaluation e = evaluate("lmin", p);
      if (e.stable) {
        stable_low = L;
        nu_max = e.nu.mean;
        if (e.nu.mean >= target) {
          lo = L;
          hi = previous;
          return true;
        }
        previous = L;
        if (L <= o_.lmin_lowest) {
          why = "stable down to the lowest L_min tried, " + shortest_text(o_.lmin_lowest) + " d";
          return false;
        }
        continue;
      }
      // Unstable at L, stable at `previous`: bisect for the limit (stability is monotone in L_min:
      // a higher L_min keeps a subset of the angle springs, all of negative stiffness).
      double unstable = L, stable = previous;
      while (stable - unstable > o_.lmin_limit_tolerance) {
        p.L_min = 0.5 * (stable + unstable);
        const CalibrationEvaluation m = evaluate("lmin", p);
        if (!m.stable) {
          unstable = p.L_min;
          continue;
        }
        stable = p.L_min;
        stable_low = p.L_min;
        nu_max = m.nu.mean;
        if (m.nu.mean >= target) {
          lo = p.L_min;
          hi = previous;
          return true;
        }
        previous = p.L_min;
      }
      why = "the lattice is unstable at L_min = " + fixed(unstable, 4) + " d";
      return false;
    }
  }

  // The target is outside what the two knobs reach: nu_low at the largest c_φ0, nu_high at the
  // smallest stable L_min (`why` says what bounds it).
  [[noreturn]] void refuse(double nu_low, double nu_high, double stable_low, const std::string& why) {
    const std::string low_at = "cphi0 = " + shortest_text(o_.cphi0_max) + " cL*d^2, lmin = " +
                               shortest_text(o_.lmin_for_cphi0) + " d";
    const std::string high_at = "lmin = " + fixed(stable_low, 4) + " d, cphi0 = " +
                                shortest_text(o_.cphi0_for_lmin) + " cL*d^2 (" + why + ")";
    throw InvalidInput("nu = " + shortest_text(o_.target_nu) + " is not reachable: reachable is " +
                       fixed(nu_low) + " <= nu <= " + fixed(nu_high) + " (measured: nu = " +
                       fixed(nu_low) + " at " + low_at + ", nu = " + fixed(nu_high) + " at " +
                       high_at + "; N = " + std::to_string(o_.lattice.cells) + ", " +
                       std::to_string(o_.realizations) + " realizations, kdev = " +
                       shortest_text(result_.evaluations.back().lattice.kdev) + ")");
  }

  // ν − target of the lattice p, whose knob (`cphi0` or `lmin`) is at `value`; an unstable lattice
  // stops the root search.
  double nu_offset(const char* knob, const QrlParameters& p, double value) {
    const CalibrationEvaluation e = evaluate(knob, p);
    if (!e.stable)
      throw UnstableLattice(std::string("at ") + knob + " = " + shortest_text(value) + ": " + e.message);
    return e.nu.mean - o_.target_nu;
  }

  internal::RootOptions root_options(double x_tolerance) const {
    internal::RootOptions r;
    r.x_tolerance = x_tolerance;
    r.f_tolerance = o_.nu_tolerance;
    r.max_evaluations = o_.max_evaluations;
    return r;
  }

  QrlParameters solve_cphi0(const QrlParameters& base) {
    const double target = o_.target_nu;
    const double nu_end = nu_at_cphi0_max(base);
    if (target < nu_end) {
      double lo = 0, hi = 0, stable_low = 0, nu_max = 0;
      std::string why;
      scan_lmin(base, 1.0, lo, hi, stable_low, nu_max, why);  // ν = 1 is never reached
      refuse(nu_end, nu_max, stable_low, why);
    }
    QrlParameters p = base;
    p.L_min = o_.lmin_for_cphi0;
    auto f = [&](double cphi0) {
      p.c_phi0 = cphi0;
      return nu_offset("cphi0", p, cphi0);
    };
    const internal::RootOptions r = root_options(o_.cphi0_tolerance);
    // ν(c_φ0 = 0) = ν0: the lattice without angle springs (the same springs and ν).
    const auto root = internal::brent_root(f, 0.0, o_.cphi0_max, result_.nu0 - target, nu_end - target, r);
    if (!root.converged) result_.converged = false;
    p.c_phi0 = root.x;
    return p;
  }

  QrlParameters solve_lmin(const QrlParameters& base) {
    const double target = o_.target_nu;
    double lo = 0, hi = 0, stable_low = 0, nu_max = 0;
    std::string why;
    if (!scan_lmin(base, target, lo, hi, stable_low, nu_max, why)) {
      const double nu_end = nu_at_cphi0_max(base);
      refuse(nu_end, nu_max, stable_low, why);
    }
    QrlParameters p = base;
    p.c_phi0 = o_.cphi0_for_lmin;
    auto f = [&](double L) {
      p.L_min = L;
      if (L >= base.a_cut) return result_.nu0 - target;  // no angle springs
      return nu_offset("lmin", p, L);
    };
    const double flo = f(lo), fhi = f(hi);
    const internal::RootOptions r = root_options(o_.lmin_tolerance);
    const auto root = internal::brent_root(f, lo, hi, flo, fhi, r);
    if (!root.converged) result_.converged = false;
    p.L_min = root.x;
    if (p.L_min >= base.a_cut) p.c_phi0 = 0.0;
    return p;
  }

  const CalibrationOptions& o_;
  CalibrationResult result_;
  std::map<std::tuple<double, double, double>, size_t> cache_;
};

}  // namespace

bool CalibrationOptions::is_valid(std::string* why) const {
  auto refuse = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  // The lattice as the calibration starts it: without angle springs (c_φ0 and L_min are found).
  QrlParameters start = lattice;
  start.c_phi0 = 0.0;
  start.L_min = start.a_cut;
  std::string reason;
  if (!start.is_valid(&reason)) return refuse(reason);
  if (realizations < 1)
    return refuse("realizations = " + std::to_string(realizations) + " is out of range: allowed is an integer >= 1");
  if (!(target_nu > -1 && target_nu < 0.5))
    return refuse("nu = " + shortest_text(target_nu) + " is out of range: allowed is -1 < nu < 0.5 (an isotropic solid)");
  if (!(target_E >= 0) || !std::isfinite(target_E))
    return refuse("E = " + shortest_text(target_E) + " is out of range: allowed is E > 0 (or no target)");
  if (find_kdev && !(kdev_lower >= 0 && kdev_lower < kdev_upper && kdev_upper < 1))
    return refuse("the k_dev bracket [" + shortest_text(kdev_lower) + ", " + shortest_text(kdev_upper) +
                  "] is out of range: allowed is 0 <= lower < upper < 1");
  if (!(cphi0_max > 0)) return refuse("cphi0_max must be > 0");
  if (!(lmin_for_cphi0 >= 0 && lmin_for_cphi0 < lattice.a_cut))
    return refuse("the L_min of the c_phi0 branch (" + shortest_text(lmin_for_cphi0) + ") must lie in [0, a_cut)");
  if (!(cphi0_for_lmin < 0)) return refuse("the c_phi0 of the L_min branch must be negative");
  if (!(lmin_step > 0) || !(lmin_lowest >= 0 && lmin_lowest < lattice.a_cut))
    return refuse("the L_min scan needs lmin_step > 0 and 0 <= lmin_lowest < a_cut");
  if (!(nu_tolerance > 0) || !(cphi0_tolerance > 0) || !(lmin_tolerance > 0) ||
      !(kdev_tolerance > 0) || !(lmin_limit_tolerance > 0) || max_evaluations < 1)
    return refuse("calibration tolerances must be > 0 and max_evaluations >= 1");
  return solver.is_valid(why);
}

CalibrationResult calibrate(const CalibrationOptions& options) { return Calibrator(options).run(); }

std::string stiffness_command(const CalibrationResult& r, const StaticOptions& solver) {
  const auto& p = r.lattice;
  std::ostringstream s;
  s << "qrl-stiffness --cells " << p.cells << " --kdev " << shortest_text(p.kdev) << " --acut "
    << shortest_text(p.a_cut) << " --cL " << shortest_text(p.c_L) << " --d " << shortest_text(p.d)
    << " --cphi0 " << shortest_text(p.c_phi0) << " --lmin " << shortest_text(p.L_min)
    << " --seed " << p.seed << " --realizations " << r.realizations;
  if (solver.components == Components::cubic) s << " --components cubic";
  if (solver.solver == LinearSolver::cholmod) s << " --solver cholmod";
  if (solver.solver == LinearSolver::cg) s << " --solver cg";
  if (solver.cg_tolerance != StaticOptions{}.cg_tolerance) s << " --cg-tol " << shortest_text(solver.cg_tolerance);
  return s.str();
}

}  // namespace qrl
