#include "studies/extreme_cases.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/text.hpp"
#include "linalg/cholmod_factor.hpp"
#include "mechanics/linear_response.hpp"
#include "mechanics/spring_system.hpp"
#include "network/network_transform.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/error.hpp"
#include "qrl/stiffness.hpp"
#include "studies/extended_precision.hpp"

namespace qrl::internal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEps = std::numeric_limits<double>::epsilon();

// The case names and notes keep the conversions the report has always used: %g, %.7g, %.2f, %e
// (printf_text, common/text.hpp).
void report(const ExtremeStudyOptions& options, const std::string& line) {
  if (options.progress) options.progress(line);
}

ExtremeCheck check(const std::string& name, double value, double bound,
                   const std::string& note = "") {
  return ExtremeCheck{name, true, value, bound, note};
}

ExtremeCheck not_run(const std::string& name, const std::string& why) {
  return ExtremeCheck{name, false, kNaN, kNaN, why};
}

// H with particle 0 removed (upper triangle), assembled as static_stiffness assembles it.
Eigen::SparseMatrix<double> hessian_upper(const Network& network) {
  return assemble_hessian_blocks(make_spring_system(network), 0).upper();
}

struct Solved {
  bool ok = false;
  StiffnessResult result;
  std::string error_kind, message;
};

Solved solve(const Network& net, const StaticOptions& o = {}) {
  Solved s;
  try {
    s.result = static_stiffness(net, o);
    s.ok = true;
  } catch (const UnstableLattice& e) {
    s.error_kind = "UnstableLattice";
    s.message = e.what();
  } catch (const SolverFailure& e) {
    s.error_kind = "SolverFailure";
    s.message = e.what();
  } catch (const InvalidInput& e) {
    s.error_kind = "InvalidInput";
    s.message = e.what();
  }
  return s;
}

// Fills C11, ν, η and the diagnostics of an accepted static result.
void describe(ExtremeOutcome& o, const StiffnessResult& r) {
  const Moduli m = analyze(r.C);
  o.C11 = m.C11;
  o.nu = m.nu;
  o.eta = m.eta;
  // Without relaxation nothing was solved: no residual, no factorisation.
  o.residual = r.diagnostics.relaxed ? r.diagnostics.residual : kNaN;
  o.rcond = r.diagnostics.relaxed ? r.diagnostics.rcond : kNaN;
}

// The independent checks of one accepted static (CHOLMOD) result. kappa: κ(H).
void standard_checks(ExtremeOutcome& o, const Network& net, const StiffnessResult& chol,
                     double kappa, bool with_nonlinear, bool with_cg) {
  const double scale = chol.C.cwiseAbs().maxCoeff();
  const auto ld = extended_precision_stiffness(net);
  const double born_ratio = std::max(1.0, ld.born.cwiseAbs().maxCoeff() / scale);
  if (!ld.positive_definite) {
    o.checks.push_back(not_run("LD", "H not positive definite in long double"));
  } else {
    // Double assembly and solve against an (almost) exact answer: a backward-stable Cholesky
    // perturbs the relaxation term ΞᵀH⁻¹Ξ by at most κ(H)·(c·ε_mach) of the Born scale. (With
    // non-negative stiffnesses H = Σ k·g⊗g and each term's perturbation is relative to itself,
    // which removes κ in practice; the bound keeps it.)
    o.checks.push_back(check("LD", relative_difference(chol.C, ld.C),
                             std::max(1e-12, 10 * kappa * kEps * born_ratio)));
  }
  if (with_cg) {
    StaticOptions cg;
    cg.solver = LinearSolver::cg;
    cg.cg_tolerance = 1e-12;
    // The default limit: block_cg's condition estimate diagonalises a dense k×k Lanczos matrix
    // (k = iterations), so a much larger limit costs O(k³) after a failure.
    cg.cg_max_iterations = 20000;
    const Solved s = solve(net, cg);
    if (!s.ok)
      o.checks.push_back(not_run("CG", s.error_kind + ": " + s.message));
    else  // C's error is quadratic in the CG residual (≤ 1e-24·κ), plus both round-offs.
      o.checks.push_back(
          check("CG", relative_difference(s.result.C, chol.C), std::max(1e-12, 10 * kappa * kEps)));
  }
  if (with_nonlinear) {
    // Central differences at ε and ε/2, Richardson-extrapolated: C(ε) = C + a·ε² + O(ε⁴), so
    // (4·C(ε/2) − C(ε))/3 = C + O(ε⁴). The ε² coefficient grows strongly with stiff angle
    // springs (measured at N = 4: |C(ε) − C|/|C| ≈ 1·ε² at c_phi0 = 10, 13·ε² at 1e3, 1.4e4·ε²
    // at 1e6), so the plain ε = 1e-4 value is shown but the extrapolation is what is checked.
    // Bound: a residual force f (relative to the force at the affine start, which is ∝ B − C)
    // moves the stress by ≲ f·max|B|/max|C| relative; 1e-7 covers the O(ε⁴) remainder while
    // |C(ε) − C| ≲ 1e-4 relative.
    const bool negative = has_negative_stiffness(make_spring_system(net));
    const std::string name = negative ? "NL(LBFGS)" : "NL(LS)";
    try {
      Matrix6d C[2];
      double force = 0;
      const double eps[2] = {1e-4, 5e-5};
      for (int k = 0; k < 2; ++k) {
        NonlinearOptions nl;
        nl.strain = eps[k];
        nl.formulation =
            negative ? NonlinearFormulation::gradient_lbfgs : NonlinearFormulation::least_squares;
        const NonlinearResult r = nonlinear_stiffness(net, nl);
        for (const auto& s : r.solves) force = std::max(force, s.relative_force);
        C[k] = r.C;
      }
      const Matrix6d exact = cubic_part(chol.C);
      const Matrix6d richardson = (4 * C[1] - C[0]) / 3;
      o.checks.push_back(check(name, relative_difference(richardson, exact),
                               std::max(1e-7, 10 * force) * born_ratio,
                               "ε 1e-4: " + scientific_text(relative_difference(C[0], exact)) +
                                   ", 5e-5: " + scientific_text(relative_difference(C[1], exact))));
    } catch (const Error& e) {
      o.checks.push_back(not_run(name, e.what()));
    }
  }
}

void settle(ExtremeOutcome& o) {
  bool all = true;
  for (const auto& c : o.checks)
    if (!c.ok()) all = false;
  o.outcome = all ? "accurate" : "WRONG";
}

// A case that static should solve: CHOLMOD (the default solver at these sizes), then the checks.
ExtremeOutcome accurate_case(const ExtremeStudyOptions& ctx, const std::string& group,
                             const std::string& name, const Network& net,
                             bool with_nonlinear = true, bool with_cg = true) {
  report(ctx, group + ": " + name);
  ExtremeOutcome o;
  o.group = group;
  o.name = name;
  StaticOptions opt;
  opt.solver = LinearSolver::cholmod;
  const Solved s = solve(net, opt);
  if (!s.ok) {
    o.outcome = "refused";
    o.message = s.error_kind + ": " + s.message;
    return o;
  }
  describe(o, s.result);
  o.kappa = hessian_condition(net);
  standard_checks(o, net, s.result, o.kappa, with_nonlinear,
                  with_cg && !has_negative_stiffness(make_spring_system(net)));
  settle(o);
  if (!s.result.diagnostics.relaxed)
    o.message = "Ξ below the no-relaxation threshold: C = Born term";
  return o;
}

// A case that static should refuse.
ExtremeOutcome refusal_case(const ExtremeStudyOptions& ctx, const std::string& group,
                            const std::string& name, const Network& net,
                            const StaticOptions& opt = {}) {
  report(ctx, group + ": " + name);
  ExtremeOutcome o;
  o.group = group;
  o.name = name;
  const Solved s = solve(net, opt);
  if (s.ok) {
    describe(o, s.result);
    o.outcome = "WRONG";
    o.message = "accepted, expected a refusal";
    return o;
  }
  o.outcome = "refused";
  o.message = s.error_kind + ": " + s.message;
  return o;
}

// k_dev from the perfect lattice (no relaxation: C = Born term in closed form) to almost touching
// sites (d_min = 0.01 d at k_dev = 0.99).
void kdev_cases(const ExtremeStudyOptions& ctx, std::vector<ExtremeOutcome>& out) {
  for (double kdev : {0.0, 1e-9, 0.5, 0.9, 0.97, 0.99}) {
    const Network net = make_quasi_random_network(extreme_lattice(ctx.cells, ctx.seed, kdev), 0);
    ExtremeOutcome o = accurate_case(ctx, "k_dev", printf_text("k_dev = %g", kdev), net);
    if (o.outcome != "refused" && kdev < 1e-6) {
      // The perfect FCC; at k_dev = 1e-9 the Born term moves by O(k_dev). k_dev = 0: Born sum
      // round-off (~1e-16·√bonds); k_dev = 1e-9: C moves linearly with the site displacements
      // (≤ 0.7·k_dev·d): a few × k_dev.
      const Matrix6d C = static_stiffness(net).C;
      o.checks.push_back(check("exact", relative_difference(C, perfect_fcc_stiffness()),
                               kdev == 0 ? 1e-13 : 10 * kdev));
      settle(o);
    }
    out.push_back(o);
  }
}

// Stiff angle springs, c_phi0 = 10, 1e3, 1e6 c_L·d² on (1.7, 1.9) d: κ(H) grows with c_phi0, and
// the dynamic path at the paper's time step does not resolve them.
void stiff_angle_cases(const ExtremeStudyOptions& ctx, std::vector<ExtremeOutcome>& out) {
  for (double cphi0 : {10.0, 1e3, 1e6}) {
    const Network net =
        make_quasi_random_network(extreme_lattice(ctx.cells, ctx.seed, 0.67, cphi0, 1.7), 0);
    ExtremeOutcome o =
        accurate_case(ctx, "c_phi0", printf_text("c_phi0 = %g c_L d^2, L_min 1.7 d", cphi0), net);
    if (o.outcome != "refused") {
      // The dynamic path with the paper's scales: dt from the bonds only (0.02π·√(d_min/d)·
      // √(m/c_L)), whatever the angle springs' stiffness. One-sided ε = 1e-4: bound 3·ε
      // (tests/stiffness/dynamic_test.cpp). 20000 steps per run (converged runs need ~4000).
      DynamicOptions d;
      d.bond_stiffness = 1.0;
      d.dmin_over_d = 1 - 0.67;
      d.max_steps = 20000;
      try {
        const DynamicResult r = dynamic_stiffness(net, d);
        o.checks.push_back(check("dyn",
                                 relative_difference(r.C, cubic_part(static_stiffness(net).C)),
                                 3 * d.strain, std::to_string(r.total_steps) + " steps"));
      } catch (const Error& e) {
        o.checks.push_back(not_run("dyn", e.what()));
      }
      settle(o);
    }
    out.push_back(o);
  }
}

// The least negative c_phi0 where stable() turns false: from −0.5, doubled until unstable (NaN,
// with `note`, when stable down to −1000), then 40 halvings; the final bracket's midpoint.
double bisect_on(const std::function<bool(double)>& stable, std::string& note) {
  double hi = 0.0, lo = -0.5;  // hi stable, lo unstable
  while (stable(lo) && lo > -1e3) {
    hi = lo;
    lo *= 2;
  }
  if (stable(lo)) {
    note = "stable down to c_phi0 = -1000";
    return kNaN;
  }
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

StabilityThreshold stability_threshold(const ExtremeStudyOptions& ctx, int cells, double lmin) {
  StabilityThreshold t;
  t.cells = cells;
  t.lmin = lmin;
  auto net_at = [&](double cphi0) {
    return make_quasi_random_network(extreme_lattice(cells, ctx.seed, 0.67, cphi0, lmin), 0);
  };
  t.hessian = bisect_on([&](double x) { return hessian_positive_definite(net_at(x)); }, t.note);
  t.stiffness = bisect_on(
      [&](double x) {
        StaticOptions o;
        o.solver = LinearSolver::cholmod;
        return solve(net_at(x), o).ok;
      },
      t.note);
  report(ctx, printf_text("thresholds N = %d, L_min = %g: c_H* = %.8g, c_C* = %.8g", cells, lmin,
                   t.hessian, t.stiffness));
  const Solved near = solve(net_at(0.99 * t.stiffness));
  if (near.ok) t.nu_near = analyze(near.result.C).nu;
  if (cells <= 4 && !std::isnan(t.hessian)) {
    // Long double: H positive definite at 0.999·c_H*, not at 1.001·c_H*; C's smallest
    // eigenvalue positive at 0.999·c_C*, negative at 1.001·c_C*.
    const auto a = extended_precision_stiffness(net_at(0.999 * t.hessian));
    const auto b = extended_precision_stiffness(net_at(1.001 * t.hessian));
    const auto e = extended_precision_stiffness(net_at(0.999 * t.stiffness));
    const auto f = extended_precision_stiffness(net_at(1.001 * t.stiffness));
    const bool h_ok = a.positive_definite && !b.positive_definite;
    const bool c_ok = e.positive_definite && min_eigenvalue(e.C) > 0 &&
                      (!f.positive_definite || !(min_eigenvalue(f.C) > 0));
    t.ld = std::string(h_ok ? "H: yes" : "H: **no**") + ", " + (c_ok ? "C: yes" : "C: **no**");
  }
  return t;
}

namespace {

// c_phi0 < 0 for L_min = 1.7 and 1.0 d: the thresholds at every bisect_cells N, the paper's
// −0.11, and cases on either side of c_C* and c_H* at the case lattice's own N.
void negative_angle_cases(const ExtremeStudyOptions& ctx, const std::vector<int>& bisect_cells,
                          std::vector<ExtremeOutcome>& out,
                          std::vector<StabilityThreshold>& thresholds) {
  for (double lmin : {1.7, 1.0}) {
    for (int cells : bisect_cells) thresholds.push_back(stability_threshold(ctx, cells, lmin));
    const StabilityThreshold* here = nullptr;
    for (const auto& t : thresholds)
      if (t.cells == ctx.cells && t.lmin == lmin) here = &t;
    auto net_at = [&](double cphi0) {
      return make_quasi_random_network(extreme_lattice(ctx.cells, ctx.seed, 0.67, cphi0, lmin), 0);
    };
    const std::string group = "c_phi0 < 0";
    out.push_back(
        accurate_case(ctx, group, printf_text("c_phi0 = -0.11, L_min %g d", lmin), net_at(-0.11)));
    if (here == nullptr || std::isnan(here->stiffness) || std::isnan(here->hessian)) continue;
    for (double f : {0.9, 0.999, 0.999999})
      out.push_back(accurate_case(
          ctx, group, printf_text("%.7g·c_C* = %.7g, L_min %g d", f, f * here->stiffness, lmin),
          net_at(f * here->stiffness)));
    out.push_back(refusal_case(
        ctx, group, printf_text("1.000001·c_C* = %.7g, L_min %g d", 1.000001 * here->stiffness, lmin),
        net_at(1.000001 * here->stiffness)));
    for (double f : {1.000001, 2.0})
      out.push_back(refusal_case(ctx, group,
                                 printf_text("%.7g·c_H* = %.7g, L_min %g d", f, f * here->hessian, lmin),
                                 net_at(f * here->hessian)));
  }
}

// a_cut below d: under-coordinated lattices, to be refused by CHOLMOD and by CG alike.
void cutoff_cases(const ExtremeStudyOptions& ctx, std::vector<ExtremeOutcome>& out) {
  struct Cut {
    double acut, cphi0, lmin;
    const char* why;
  };
  for (const Cut& k :
       {Cut{0.34, 0.0, 1.7, "just above d_min = 0.33 d"}, Cut{0.95, 0.0, 1.7, "below d"},
        Cut{0.95, 1.0, 0.5, "below d, angle springs on (0.5, 0.95) d"}}) {
    QrlParameters p =
        extreme_lattice(ctx.cells, ctx.seed, 0.67, k.cphi0, k.cphi0 == 0 ? k.acut : k.lmin);
    p.a_cut = k.acut;
    const Network net = make_quasi_random_network(p, 0);
    std::vector<int> count(static_cast<size_t>(net.particle_count()), 0);
    for (const auto& b : net.bonds()) {
      ++count[static_cast<size_t>(b.i)];
      ++count[static_cast<size_t>(b.j)];
    }
    const long under = std::count_if(count.begin(), count.end(), [](int c) { return c < 3; });
    const std::string name =
        printf_text("a_cut = %g d (%s; mean %.2f bonds per particle, %ld of %d with < 3)", k.acut, k.why,
             2.0 * static_cast<double>(net.bonds().size()) / net.particle_count(), under,
             net.particle_count()) +
        (net.angles().empty() ? "" : ", " + std::to_string(net.angles().size()) + " angle springs");
    out.push_back(refusal_case(ctx, "a_cut", name, net));
    StaticOptions cg;
    cg.solver = LinearSolver::cg;
    // 2000, not the default 20000: if CG fails, block_cg's condition estimate diagonalises a
    // dense k×k matrix (k = iterations): 3.2 GB and hours at k = 20000 (see the report).
    cg.cg_max_iterations = 2000;
    out.push_back(refusal_case(ctx, "a_cut", name + ", solver cg (max 2000 iterations)", net, cg));
  }
}

// Units: d, c_L and m scaled by 1e±9 must leave C·d/c_L unchanged (static, nonlinear, dynamic).
void scaling_cases(const ExtremeStudyOptions& ctx, std::vector<ExtremeOutcome>& out) {
  const QrlParameters base =
      extreme_lattice(ctx.cells, ctx.seed, 0.67, 1.0, 1.7);  // bonds and angle springs
  const Network base_net = make_quasi_random_network(base, 0);
  const Matrix6d C0 = static_stiffness(base_net).C;
  NonlinearOptions nl;  // defaults (LBFGS)
  const Matrix6d N0 = nonlinear_stiffness(base_net, nl).C;
  DynamicOptions dyn;
  dyn.bond_stiffness = base.c_L;
  dyn.dmin_over_d = 1 - base.kdev;
  const DynamicResult D0 = dynamic_stiffness(base_net, dyn);
  struct Scale {
    double d, cL, m;
    const char* name;
  };
  for (const Scale& s :
       {Scale{1e-9, 1, 1, "d × 1e-9"}, Scale{1e9, 1, 1, "d × 1e9"}, Scale{1, 1e-9, 1, "c_L × 1e-9"},
        Scale{1, 1e9, 1, "c_L × 1e9"}, Scale{1, 1, 1e-9, "m × 1e-9"}, Scale{1, 1, 1e9, "m × 1e9"},
        Scale{1e-9, 1e-9, 1e-9, "d, c_L, m × 1e-9"}, Scale{1e9, 1e9, 1e9, "d, c_L, m × 1e9"},
        Scale{1e-9, 1e9, 1, "d × 1e-9, c_L × 1e9"}}) {
    QrlParameters p = base;
    p.d = s.d;
    p.c_L = s.cL;
    const Network net = make_quasi_random_network(p, 0);
    const double unit = s.cL / s.d;  // C scales as c_L/d
    ExtremeOutcome o = accurate_case(ctx, "units", std::string(s.name) + " (c_phi0 = 1, L_min 1.7)",
                                     net, false, false);
    if (o.outcome == "refused") {
      out.push_back(o);
      continue;
    }
    const Matrix6d C = static_stiffness(net).C / unit;
    o.C11 = analyze(C).C11;  // shown in c_L/d
    // Positions are d·(FCC site + displacement) rounded: relative round-off of the geometry,
    // amplified by the relaxation's sensitivity; c_L scales exactly up to one rounding per
    // stiffness (powers of ten are not exact in binary).
    o.checks.push_back(check("scaling", relative_difference(C, C0), 1e-12));
    try {
      const Matrix6d N = nonlinear_stiffness(net, nl).C / unit;
      // LBFGS stops on its line search's round-off (≈1e-7..3e-6 relative force): the stopping
      // point depends on rounding, so the scaled run agrees with the unscaled one only to the
      // nonlinear path's own accuracy, ≈ 5e-8 (nonlinear_test.cpp); 1e-6 with margin.
      o.checks.push_back(check("NL scaling", relative_difference(N, N0), 1e-6));
    } catch (const Error& e) {
      o.checks.push_back(not_run("NL scaling", e.what()));
    }
    if (s.m != 1 || s.cL != 1) {
      DynamicOptions d = dyn;
      d.bond_stiffness = s.cL;
      d.mass = s.m;
      try {
        const DynamicResult D = dynamic_stiffness(net, d);
        // dt ∝ √(m/c_L), β ∝ √(c_L·m): the scaled trajectory is the same in reduced variables up
        // to one rounding of each parameter per step, and stops at the same step.
        o.checks.push_back(check(
            "dyn scaling", relative_difference(D.C / unit, D0.C), 1e-9,
            std::to_string(D.total_steps) + " vs " + std::to_string(D0.total_steps) + " steps"));
      } catch (const Error& e) {
        o.checks.push_back(not_run("dyn scaling", e.what()));
      }
    }
    settle(o);
    out.push_back(o);
  }
}

// Stiffness contrast: every 10th bond, or a stiff spherical inclusion, × R. Outcome from the
// default solver (automatic, starting with CG even at this size); checks: each static solver
// against the long-double spring sum (accepted ⇒ within the promise; refused ⇒ n/a with its
// reason), and the cross-checks on the measured entries.
void contrast_cases(const ExtremeStudyOptions& ctx, std::vector<ExtremeOutcome>& out) {
  const Network base = make_quasi_random_network(extreme_lattice(ctx.cells, ctx.seed, 0.67), 0);
  const double promise = promised_relative_error(StaticOptions{});
  for (const bool inclusion : {false, true}) {
    for (const double R : {1e2, 1e4, 1e6, 1e8, 1e10, 1e12}) {
      const Network net = inclusion ? with_stiff_inclusion(base, R, 0.25)
                                    : with_every_nth_bond_stiffened(base, R, 10);
      const std::string name =
          printf_text("%s × %g", inclusion ? "inclusion (r = L/4)" : "every 10th bond", R);
      report(ctx, "contrast: " + name);
      ExtremeOutcome o;
      o.group = "contrast";
      o.name = name;
      StaticOptions automatic;
      automatic.cg_min_unknowns = 0;
      const Solved s = solve(net, automatic);
      const auto ld = extended_precision_stiffness(net);
      // The reference's own error: (4·ε_LD·R)² from its assembly plus its Cholesky's, far below
      // 10·ε_LD·R (ε_LD = 5.4e-20), which the bound adds to the promise.
      const double bound = promise + 10 * 5.4e-20 * R;
      if (s.ok) {
        describe(o, s.result);
        o.message = "error estimate " + scientific_text(s.result.diagnostics.error_estimate) +
                    ", solver " + s.result.diagnostics.solver +
                    (s.result.diagnostics.fallback.empty() ? "" : " (fell back from CG)");
        o.checks.push_back(check("auto", relative_difference(s.result.C, ld.C_spring_sum), bound));
      } else {
        o.outcome = "refused";
        o.message = s.error_kind + ": " + s.message;
      }
      for (const auto solver : {LinearSolver::cholmod, LinearSolver::cg}) {
        StaticOptions opt;
        opt.solver = solver;
        const std::string label = solver == LinearSolver::cg ? "CG" : "CHOLMOD";
        const Solved one = solve(net, opt);
        if (one.ok)
          o.checks.push_back(
              check(label, relative_difference(one.result.C, ld.C_spring_sum), bound));
        else
          o.checks.push_back(not_run(label, one.error_kind + ": " + one.message));
      }
      const Matrix6d exact = cubic_part(ld.C_spring_sum);
      try {  // one-sided ε = 1e-4: bound 3·ε, as for the other dynamic rows
        DynamicOptions d;
        d.max_steps = 20000;
        const DynamicResult r = dynamic_stiffness(net, d);
        o.checks.push_back(check("dyn", relative_difference(r.C, exact), 3 * d.strain,
                                 std::to_string(r.total_steps) + " steps"));
      } catch (const Error& e) {
        o.checks.push_back(not_run("dyn", e.what()));
      }
      try {  // central differences at ε = 1e-4: O(ε²) ≈ 1e-8 of C, 1e-6 with margin
        const NonlinearResult r = nonlinear_stiffness(net, NonlinearOptions{});
        o.checks.push_back(check("NL", relative_difference(r.C, exact), 1e-6));
      } catch (const Error& e) {
        o.checks.push_back(not_run("NL", e.what()));
      }
      if (s.ok) settle(o);
      out.push_back(o);
    }
  }
}

}  // namespace

int ExtremeStudy::wrong() const {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [](const ExtremeOutcome& o) {
    return o.outcome != "accurate" && o.outcome != "refused";
  }));
}

ExtremeStudy run_extreme_cases(const ExtremeStudyOptions& options) {
  ExtremeStudy study;
  study.cells = options.cells;
  study.seed = options.seed;
  auto done = [&] {
    if (options.group_done) options.group_done(study.rows);
  };
  kdev_cases(options, study.rows);
  done();
  stiff_angle_cases(options, study.rows);
  done();
  negative_angle_cases(options, options.bisect_cells, study.rows, study.thresholds);
  done();
  cutoff_cases(options, study.rows);
  done();
  scaling_cases(options, study.rows);
  done();
  contrast_cases(options, study.rows);
  done();
  return study;
}

QrlParameters extreme_lattice(int cells, std::uint64_t seed, double kdev, double cphi0,
                              double lmin) {
  QrlParameters p;
  p.cells = cells;
  p.kdev = kdev;
  p.c_phi0 = cphi0;
  p.L_min = lmin;
  p.seed = seed;
  return p;
}

Matrix6d cubic_part(const Matrix6d& full) {
  return cubic_tensor(full(0, 0), 0.5 * (full(1, 0) + full(2, 0)), full(5, 5));
}

Matrix6d perfect_fcc_stiffness() {
  const double C11 = std::sqrt(2.0) + 2.0 + 2.0 * std::sqrt(6.0);
  const double C12 = std::sqrt(2.0) / 2.0 + std::sqrt(6.0);
  Matrix6d exact = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) exact(i, j) = i == j ? C11 : C12;
    exact(i + 3, i + 3) = C12;  // C44 = C12: the Cauchy relation of central pair forces
  }
  return exact;
}

double min_eigenvalue(const Matrix6d& C) {
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(C).eigenvalues()(0);
}

double hessian_condition(const Network& network) {
  const Eigen::MatrixXd upper = Eigen::MatrixXd(hessian_upper(network));
  const Eigen::MatrixXd H = upper.selfadjointView<Eigen::Upper>();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H, Eigen::EigenvaluesOnly);
  const auto& v = eig.eigenvalues();
  return v(0) > 0 ? v(v.size() - 1) / v(0) : kNaN;
}

bool hessian_positive_definite(const Network& network) {
  try {
    const CholmodFactor factor(hessian_upper(network), Ordering::metis);
    return true;
  } catch (const UnstableLattice&) {
    return false;
  }
}

std::string scientific_text(double v, int digits) {
  if (std::isnan(v)) return "–";
  return printf_text("%.*e", digits, v);
}

}  // namespace qrl::internal
