// qrl-extreme: stiff and extreme cases of the static stiffness (issue 4 §5), as a markdown report.
// Every case is either solved accurately — shown by diagnostics (CHOLMOD residual and rcond) and
// by independent checks — or refused with a clear message. The checks:
//   LD        the same C from H, Ξ, B assembled in long double straight from the network and a
//             dense long-double Cholesky (src/studies/extended_precision.hpp): independent of
//             the double assembly, of CHOLMOD and of CG, and 2000× more precise;
//   CG        static CG at tolerance 1e-12 against the CHOLMOD answer;
//   NL        the nonlinear path (Ceres at ±1e-4: least squares for non-negative stiffnesses,
//             LBFGS otherwise), O(ε²) ≈ 1e-8 plus the minimiser's tolerance;
//   exact     the closed form of the perfect FCC (conventions §7), or the exact scaling law of C.
// A case is "accurate" when static succeeded and every check agrees within its bound (stated in
// the report), "refused" when static threw (the message is shown), and "WRONG" when static
// succeeded but a check disagrees: solved silently wrong, a bug.
//
//   qrl-extreme --markdown docs/extreme_cases.md
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <initializer_list>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "app/atomic_file.hpp"
#include "app/blas_startup.hpp"
#include "app/cli_numbers.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/tool_main.hpp"
#include "network/network_transform.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "linalg/cholmod_factor.hpp"
#include "network/network_transform.hpp"
#include "studies/extended_precision.hpp"

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEps = std::numeric_limits<double>::epsilon();

double relative(const qrl::Matrix6d& a, const qrl::Matrix6d& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

// Cubic tensor of C (C11 = C_11, C12 = mean(C_21, C_31), C44 = C_66), as the paper's load cases
// measure it: for comparing with the nonlinear path at LoadCases::paper.
qrl::Matrix6d cubic_part(const qrl::Matrix6d& full) {
  return qrl::cubic_tensor(full(0, 0), 0.5 * (full(1, 0) + full(2, 0)), full(5, 5));
}

std::string sci(double v, int digits = 1) {
  if (std::isnan(v)) return "–";
  return fmt::format("{:.{}e}", v, digits);
}

std::string one_line(std::string s, size_t max_length = 400) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '|', '/');
  if (s.size() > max_length) s = s.substr(0, max_length) + " …";
  return s;
}

struct Check {
  std::string name;
  bool ran = false;     // false: the check could not be made (note says why); not a failure
  double value = kNaN;  // agreement (relative to max|reference|)
  double bound = kNaN;  // accepted when value <= bound
  std::string note;
  bool ok() const { return !ran || value <= bound; }
};

Check check(const std::string& name, double value, double bound, const std::string& note = "") {
  Check c;
  c.name = name;
  c.ran = true;
  c.value = value;
  c.bound = bound;
  c.note = note;
  return c;
}

Check not_run(const std::string& name, const std::string& why) {
  Check c;
  c.name = name;
  c.note = why;
  return c;
}

struct Outcome {
  std::string group, name;
  std::string outcome;  // accurate, refused, WRONG, unexpected
  double C11 = kNaN, nu = kNaN, eta = kNaN, residual = kNaN, rcond = kNaN, kappa = kNaN;
  std::vector<Check> checks;
  std::string message;
};

struct Context {
  int cells = 4;
  std::uint64_t seed = 1;
  bool quiet = false;
  std::function<void(const std::string&)> progress;
};

qrl::QrlParameters lattice(const Context& ctx, double kdev = 0.67, double cphi0 = 0.0,
                           double lmin = 1.7) {
  qrl::QrlParameters p;
  p.cells = ctx.cells;
  p.kdev = kdev;
  p.c_phi0 = cphi0;
  p.L_min = lmin;
  p.seed = ctx.seed;
  return p;
}

bool has_negative(const qrl::Network& net) {
  for (const auto& b : net.bonds())
    if (b.stiffness < 0) return true;
  for (const auto& a : net.angles())
    if (a.stiffness < 0) return true;
  return false;
}

// H = Σ k·g⊗g at rest (bonds and angle springs), particle 0 removed, as dense or sparse upper
// triangle: assembled here, in double, from the network (not by mechanics/linear_response), for
// κ(H) and for CHOLMOD's verdict on H alone.
std::vector<Eigen::Triplet<double>> hessian_triplets(const qrl::Network& net) {
  std::vector<Eigen::Triplet<double>> t;
  auto arm = [&](int from, int to) {
    return net.minimum_image(net.positions()[static_cast<size_t>(to)] -
                             net.positions()[static_cast<size_t>(from)]);
  };
  auto add = [&](std::initializer_list<int> particles, std::initializer_list<Eigen::Vector3d> grads,
                 double k) {
    const std::vector<int> p(particles);
    const std::vector<Eigen::Vector3d> g(grads);
    for (size_t a = 0; a < p.size(); ++a)
      for (size_t b = 0; b < p.size(); ++b) {
        if (p[a] == 0 || p[b] == 0) continue;  // particle 0 fixed
        const Eigen::Matrix3d block = k * g[a] * g[b].transpose();
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) {
            const int r = 3 * (p[a] - 1) + i, c = 3 * (p[b] - 1) + j;
            if (r <= c) t.emplace_back(r, c, block(i, j));
          }
      }
  };
  for (const auto& b : net.bonds()) {
    const Eigen::Vector3d u = arm(b.i, b.j).normalized();
    add({b.i, b.j}, {-u, u}, b.stiffness);
  }
  for (const auto& s : net.angles()) {
    const Eigen::Vector3d a = arm(s.vertex, s.arm1), b = arm(s.vertex, s.arm2);
    const Eigen::Vector3d ua = a.normalized(), ub = b.normalized();
    const double c = ua.dot(ub), sn = ua.cross(ub).norm();
    const Eigen::Vector3d ga = (c * ua - ub) / (a.norm() * sn), gb = (c * ub - ua) / (b.norm() * sn);
    add({s.vertex, s.arm1, s.arm2}, {-(ga + gb), ga, gb}, s.stiffness);
  }
  return t;
}

Eigen::SparseMatrix<double> hessian_upper(const qrl::Network& net) {
  const int n = 3 * net.particle_count() - 3;
  Eigen::SparseMatrix<double> H(n, n);
  const auto t = hessian_triplets(net);
  H.setFromTriplets(t.begin(), t.end());
  H.makeCompressed();
  return H;
}

// κ(H) = λ_max/λ_min from the dense eigenvalues (NaN unless H is positive definite).
double hessian_condition(const qrl::Network& net) {
  const Eigen::MatrixXd upper = Eigen::MatrixXd(hessian_upper(net));
  const Eigen::MatrixXd H = upper.selfadjointView<Eigen::Upper>();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H, Eigen::EigenvaluesOnly);
  const auto& v = eig.eigenvalues();
  return v(0) > 0 ? v(v.size() - 1) / v(0) : kNaN;
}

// CHOLMOD's verdict on H alone.
bool hessian_positive_definite(const qrl::Network& net) {
  try {
    const qrl::internal::CholmodFactor factor(hessian_upper(net), qrl::Ordering::metis);
    return true;
  } catch (const qrl::UnstableLattice&) {
    return false;
  }
}

struct Solved {
  bool ok = false;
  qrl::StiffnessResult result;
  std::string error_kind, message;
};

Solved solve(const qrl::Network& net, const qrl::StaticOptions& o = {}) {
  Solved s;
  try {
    s.result = qrl::static_stiffness(net, o);
    s.ok = true;
  } catch (const qrl::UnstableLattice& e) {
    s.error_kind = "UnstableLattice";
    s.message = e.what();
  } catch (const qrl::SolverFailure& e) {
    s.error_kind = "SolverFailure";
    s.message = e.what();
  } catch (const qrl::InvalidInput& e) {
    s.error_kind = "InvalidInput";
    s.message = e.what();
  }
  return s;
}

// Fills C11, ν, η and the diagnostics of an accepted static result.
void describe(Outcome& o, const qrl::StiffnessResult& r) {
  const qrl::Moduli m = qrl::analyze(r.C);
  o.C11 = m.C11;
  o.nu = m.nu;
  o.eta = m.eta;
  // Without relaxation nothing was solved: no residual, no factorisation.
  o.residual = r.diagnostics.relaxed ? r.diagnostics.residual : kNaN;
  o.rcond = r.diagnostics.relaxed ? r.diagnostics.rcond : kNaN;
}

// The independent checks of one accepted static (CHOLMOD) result. kappa: κ(H).
void standard_checks(Outcome& o, const qrl::Network& net, const qrl::StiffnessResult& chol,
                     double kappa, bool with_nonlinear, bool with_cg) {
  const double scale = chol.C.cwiseAbs().maxCoeff();
  const auto ld = qrl::internal::extended_precision_stiffness(net);
  const double born_ratio = std::max(1.0, ld.born.cwiseAbs().maxCoeff() / scale);
  if (!ld.positive_definite) {
    o.checks.push_back(not_run("LD", "H not positive definite in long double"));
  } else {
    // Double assembly and solve against an (almost) exact answer: a backward-stable Cholesky
    // perturbs the relaxation term ΞᵀH⁻¹Ξ by at most κ(H)·(c·ε_mach) of the Born scale. (With
    // non-negative stiffnesses H = Σ k·g⊗g and each term's perturbation is relative to itself,
    // which removes κ in practice; the bound keeps it.)
    o.checks.push_back(check("LD", relative(chol.C, ld.C),
                             std::max(1e-12, 10 * kappa * kEps * born_ratio)));
  }
  if (with_cg) {
    qrl::StaticOptions cg;
    cg.solver = qrl::LinearSolver::cg;
    cg.cg_tolerance = 1e-12;
    // The default limit: block_cg's condition estimate diagonalises a dense k×k Lanczos matrix
    // (k = iterations), so a much larger limit costs O(k³) after a failure.
    cg.cg_max_iterations = 20000;
    const Solved s = solve(net, cg);
    if (!s.ok)
      o.checks.push_back(not_run("CG", s.error_kind + ": " + s.message));
    else  // C's error is quadratic in the CG residual (≤ 1e-24·κ), plus both round-offs.
      o.checks.push_back(check("CG", relative(s.result.C, chol.C), std::max(1e-12, 10 * kappa * kEps)));
  }
  if (with_nonlinear) {
    // Central differences at ε and ε/2, Richardson-extrapolated: C(ε) = C + a·ε² + O(ε⁴), so
    // (4·C(ε/2) − C(ε))/3 = C + O(ε⁴). The ε² coefficient grows strongly with stiff angle
    // springs (measured at N = 4: |C(ε) − C|/|C| ≈ 1·ε² at c_phi0 = 10, 13·ε² at 1e3, 1.4e4·ε²
    // at 1e6), so the plain ε = 1e-4 value is shown but the extrapolation is what is checked.
    // Bound: a residual force f (relative to the force at the affine start, which is ∝ B − C)
    // moves the stress by ≲ f·max|B|/max|C| relative; 1e-7 covers the O(ε⁴) remainder while
    // |C(ε) − C| ≲ 1e-4 relative.
    const bool negative = has_negative(net);
    const std::string name = negative ? "NL(LBFGS)" : "NL(LS)";
    try {
      qrl::Matrix6d C[2];
      double force = 0;
      const double eps[2] = {1e-4, 5e-5};
      for (int k = 0; k < 2; ++k) {
        qrl::NonlinearOptions nl;
        nl.strain = eps[k];
        nl.formulation = negative ? qrl::NonlinearFormulation::gradient_lbfgs
                                  : qrl::NonlinearFormulation::least_squares;
        const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, nl);
        for (const auto& s : r.solves) force = std::max(force, s.relative_force);
        C[k] = r.C;
      }
      const qrl::Matrix6d exact = cubic_part(chol.C);
      const qrl::Matrix6d richardson = (4 * C[1] - C[0]) / 3;
      o.checks.push_back(check(name, relative(richardson, exact),
                               std::max(1e-7, 10 * force) * born_ratio,
                               fmt::format("ε 1e-4: {}, 5e-5: {}", sci(relative(C[0], exact)),
                                           sci(relative(C[1], exact)))));
    } catch (const qrl::Error& e) {
      o.checks.push_back(not_run(name, e.what()));
    }
  }
}

void settle(Outcome& o) {
  bool all = true;
  for (const auto& c : o.checks)
    if (!c.ok()) all = false;
  o.outcome = all ? "accurate" : "WRONG";
}

// A case that static should solve: CHOLMOD (the default solver at these sizes), then the checks.
Outcome accurate_case(const Context& ctx, const std::string& group, const std::string& name,
                      const qrl::Network& net, bool with_nonlinear = true, bool with_cg = true) {
  ctx.progress(group + ": " + name);
  Outcome o;
  o.group = group;
  o.name = name;
  qrl::StaticOptions opt;
  opt.solver = qrl::LinearSolver::cholmod;
  const Solved s = solve(net, opt);
  if (!s.ok) {
    o.outcome = "refused";
    o.message = s.error_kind + ": " + s.message;
    return o;
  }
  describe(o, s.result);
  o.kappa = hessian_condition(net);
  standard_checks(o, net, s.result, o.kappa, with_nonlinear, with_cg && !has_negative(net));
  settle(o);
  if (!s.result.diagnostics.relaxed) o.message = "Ξ below the no-relaxation threshold: C = Born term";
  return o;
}

// A case that static should refuse.
Outcome refusal_case(const Context& ctx, const std::string& group, const std::string& name,
                     const qrl::Network& net, const qrl::StaticOptions& opt = {}) {
  ctx.progress(group + ": " + name);
  Outcome o;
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

// ---------------------------------------------------------------------------------------------

void kdev_cases(const Context& ctx, std::vector<Outcome>& out) {
  for (double kdev : {0.0, 1e-9, 0.5, 0.9, 0.97, 0.99}) {
    const qrl::Network net = qrl::make_quasi_random_network(lattice(ctx, kdev), 0);
    Outcome o = accurate_case(ctx, "k_dev", fmt::format("k_dev = {:g}", kdev), net);
    if (o.outcome != "refused" && kdev < 1e-6) {
      // The perfect FCC (conventions §7); at k_dev = 1e-9 the Born term moves by O(k_dev).
      const double C11 = std::sqrt(2.0) + 2.0 + 2.0 * std::sqrt(6.0);
      const double C12 = std::sqrt(2.0) / 2.0 + std::sqrt(6.0);
      qrl::Matrix6d exact = qrl::Matrix6d::Zero();
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) exact(i, j) = i == j ? C11 : C12;
        exact(i + 3, i + 3) = C12;
      }
      const qrl::Matrix6d C = qrl::static_stiffness(net).C;
      // k_dev = 0: Born sum round-off (~1e-16·√bonds); k_dev = 1e-9: C moves linearly with the
      // site displacements (≤ 0.7·k_dev·d): a few × k_dev.
      o.checks.push_back(check("exact", relative(C, exact), kdev == 0 ? 1e-13 : 10 * kdev));
      settle(o);
    }
    out.push_back(o);
  }
}

void stiff_angle_cases(const Context& ctx, std::vector<Outcome>& out) {
  for (double cphi0 : {10.0, 1e3, 1e6}) {
    const qrl::Network net = qrl::make_quasi_random_network(lattice(ctx, 0.67, cphi0, 1.7), 0);
    Outcome o = accurate_case(ctx, "c_phi0", fmt::format("c_phi0 = {:g} c_L d^2, L_min 1.7 d", cphi0), net);
    if (o.outcome != "refused") {
      // The dynamic path with the paper's scales: dt from the bonds only (0.02π·√(d_min/d)·
      // √(m/c_L)), whatever the angle springs' stiffness. One-sided ε = 1e-4: bound 3·ε
      // (tests/stiffness/dynamic_test.cpp). 20000 steps per run (converged runs need ~4000).
      qrl::DynamicOptions d;
      d.bond_stiffness = 1.0;
      d.dmin_over_d = 1 - 0.67;
      d.max_steps = 20000;
      try {
        const qrl::DynamicResult r = qrl::dynamic_stiffness(net, d);
        o.checks.push_back(check("dyn", relative(r.C, cubic_part(qrl::static_stiffness(net).C)),
                                 3 * d.strain, fmt::format("{} steps", r.total_steps)));
      } catch (const qrl::Error& e) {
        o.checks.push_back(not_run("dyn", e.what()));
      }
      settle(o);
    }
    out.push_back(o);
  }
}

// Two stability thresholds on c_phi0 < 0, both by bisection (40 halvings between a stable and an
// unstable value):
//   c_H*  CHOLMOD's verdict on H alone (H assembled here): below it H is indefinite;
//   c_C*  static_stiffness accepts (H positive definite and C positive definite). As H nears
//         singularity from the stable side, a soft mode that couples to strain makes
//         ΞᵀH⁻¹Ξ → +∞, so C loses positive definiteness first, at a slightly less negative
//         c_phi0 (c_C* ≥ c_H*); a soft mode that does not couple leaves c_C* = c_H*.
struct Threshold {
  int cells = 0;
  double lmin = 0;
  double hessian = kNaN, stiffness = kNaN;  // c_H*, c_C*
  std::string ld;  // long-double confirmation (N ≤ 4)
  double nu_near = kNaN;  // ν at 0.99·c_C*
  std::string note;
};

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

Threshold bisect(const Context& ctx, int cells, double lmin) {
  Threshold t;
  t.cells = cells;
  t.lmin = lmin;
  Context c = ctx;
  c.cells = cells;
  auto net_at = [&](double cphi0) {
    return qrl::make_quasi_random_network(lattice(c, 0.67, cphi0, lmin), 0);
  };
  t.hessian = bisect_on([&](double x) { return hessian_positive_definite(net_at(x)); }, t.note);
  t.stiffness = bisect_on(
      [&](double x) {
        qrl::StaticOptions o;
        o.solver = qrl::LinearSolver::cholmod;
        return solve(net_at(x), o).ok;
      },
      t.note);
  ctx.progress(fmt::format("thresholds N = {}, L_min = {}: c_H* = {:.8g}, c_C* = {:.8g}", cells,
                           lmin, t.hessian, t.stiffness));
  const Solved near = solve(net_at(0.99 * t.stiffness));
  if (near.ok) t.nu_near = qrl::analyze(near.result.C).nu;
  if (cells <= 4 && !std::isnan(t.hessian)) {
    // Long double: H positive definite at 0.999·c_H*, not at 1.001·c_H*; C's smallest
    // eigenvalue positive at 0.999·c_C*, negative at 1.001·c_C*.
    auto min_eig = [](const qrl::Matrix6d& C) {
      return Eigen::SelfAdjointEigenSolver<qrl::Matrix6d>(C).eigenvalues()(0);
    };
    const auto a = qrl::internal::extended_precision_stiffness(net_at(0.999 * t.hessian));
    const auto b = qrl::internal::extended_precision_stiffness(net_at(1.001 * t.hessian));
    const auto e = qrl::internal::extended_precision_stiffness(net_at(0.999 * t.stiffness));
    const auto f = qrl::internal::extended_precision_stiffness(net_at(1.001 * t.stiffness));
    const bool h_ok = a.positive_definite && !b.positive_definite;
    const bool c_ok = e.positive_definite && min_eig(e.C) > 0 &&
                      (!f.positive_definite || !(min_eig(f.C) > 0));
    t.ld = std::string(h_ok ? "H: yes" : "H: **no**") + ", " + (c_ok ? "C: yes" : "C: **no**");
  }
  return t;
}

void negative_angle_cases(const Context& ctx, const std::vector<int>& bisect_cells,
                          std::vector<Outcome>& out, std::vector<Threshold>& thresholds) {
  for (double lmin : {1.7, 1.0}) {
    for (int cells : bisect_cells) thresholds.push_back(bisect(ctx, cells, lmin));
    const Threshold* here = nullptr;
    for (const auto& t : thresholds)
      if (t.cells == ctx.cells && t.lmin == lmin) here = &t;
    auto net_at = [&](double cphi0) {
      return qrl::make_quasi_random_network(lattice(ctx, 0.67, cphi0, lmin), 0);
    };
    const std::string group = "c_phi0 < 0";
    out.push_back(accurate_case(ctx, group, fmt::format("c_phi0 = -0.11, L_min {:g} d", lmin),
                                net_at(-0.11)));
    if (here == nullptr || std::isnan(here->stiffness) || std::isnan(here->hessian)) continue;
    for (double f : {0.9, 0.999, 0.999999})
      out.push_back(accurate_case(
          ctx, group, fmt::format("{:.7g}·c_C* = {:.7g}, L_min {:g} d", f, f * here->stiffness, lmin),
          net_at(f * here->stiffness)));
    out.push_back(refusal_case(
        ctx, group,
        fmt::format("1.000001·c_C* = {:.7g}, L_min {:g} d", 1.000001 * here->stiffness, lmin),
        net_at(1.000001 * here->stiffness)));
    for (double f : {1.000001, 2.0})
      out.push_back(refusal_case(
          ctx, group, fmt::format("{:.7g}·c_H* = {:.7g}, L_min {:g} d", f, f * here->hessian, lmin),
          net_at(f * here->hessian)));
  }
}

void cutoff_cases(const Context& ctx, std::vector<Outcome>& out) {
  struct Cut {
    double acut, cphi0, lmin;
    const char* why;
  };
  for (const Cut& k : {Cut{0.34, 0.0, 1.7, "just above d_min = 0.33 d"},
                       Cut{0.95, 0.0, 1.7, "below d"},
                       Cut{0.95, 1.0, 0.5, "below d, angle springs on (0.5, 0.95) d"}}) {
    qrl::QrlParameters p = lattice(ctx, 0.67, k.cphi0, k.cphi0 == 0 ? k.acut : k.lmin);
    p.a_cut = k.acut;
    const qrl::Network net = qrl::make_quasi_random_network(p, 0);
    std::vector<int> count(static_cast<size_t>(net.particle_count()), 0);
    for (const auto& b : net.bonds()) {
      ++count[static_cast<size_t>(b.i)];
      ++count[static_cast<size_t>(b.j)];
    }
    const long under = std::count_if(count.begin(), count.end(), [](int c) { return c < 3; });
    const std::string name = fmt::format(
        "a_cut = {:g} d ({}; mean {:.2f} bonds per particle, {} of {} with < 3){}", k.acut, k.why,
        2.0 * static_cast<double>(net.bonds().size()) / net.particle_count(), under,
        net.particle_count(),
        net.angles().empty() ? "" : fmt::format(", {} angle springs", net.angles().size()));
    out.push_back(refusal_case(ctx, "a_cut", name, net));
    qrl::StaticOptions cg;
    cg.solver = qrl::LinearSolver::cg;
    // 2000, not the default 20000: if CG fails, block_cg's condition estimate diagonalises a
    // dense k×k matrix (k = iterations): 3.2 GB and hours at k = 20000 (see the report).
    cg.cg_max_iterations = 2000;
    out.push_back(refusal_case(ctx, "a_cut", name + ", solver cg (max 2000 iterations)", net, cg));
  }
}

void scaling_cases(const Context& ctx, std::vector<Outcome>& out) {
  const qrl::QrlParameters base = lattice(ctx, 0.67, 1.0, 1.7);  // bonds and angle springs
  const qrl::Network base_net = qrl::make_quasi_random_network(base, 0);
  const qrl::Matrix6d C0 = qrl::static_stiffness(base_net).C;
  qrl::NonlinearOptions nl;  // defaults (LBFGS)
  const qrl::Matrix6d N0 = qrl::nonlinear_stiffness(base_net, nl).C;
  qrl::DynamicOptions dyn;
  dyn.bond_stiffness = base.c_L;
  dyn.dmin_over_d = 1 - base.kdev;
  const qrl::DynamicResult D0 = qrl::dynamic_stiffness(base_net, dyn);
  struct Scale {
    double d, cL, m;
    const char* name;
  };
  for (const Scale& s : {Scale{1e-9, 1, 1, "d × 1e-9"}, Scale{1e9, 1, 1, "d × 1e9"},
                         Scale{1, 1e-9, 1, "c_L × 1e-9"}, Scale{1, 1e9, 1, "c_L × 1e9"},
                         Scale{1, 1, 1e-9, "m × 1e-9"}, Scale{1, 1, 1e9, "m × 1e9"},
                         Scale{1e-9, 1e-9, 1e-9, "d, c_L, m × 1e-9"},
                         Scale{1e9, 1e9, 1e9, "d, c_L, m × 1e9"},
                         Scale{1e-9, 1e9, 1, "d × 1e-9, c_L × 1e9"}}) {
    qrl::QrlParameters p = base;
    p.d = s.d;
    p.c_L = s.cL;
    const qrl::Network net = qrl::make_quasi_random_network(p, 0);
    const double unit = s.cL / s.d;  // C scales as c_L/d
    Outcome o = accurate_case(ctx, "units", std::string(s.name) + " (c_phi0 = 1, L_min 1.7)", net,
                              false, false);
    if (o.outcome == "refused") {
      out.push_back(o);
      continue;
    }
    const qrl::Matrix6d C = qrl::static_stiffness(net).C / unit;
    o.C11 = qrl::analyze(C).C11;  // shown in c_L/d
    // Positions are d·(FCC site + displacement) rounded: relative round-off of the geometry,
    // amplified by the relaxation's sensitivity; c_L scales exactly up to one rounding per
    // stiffness (powers of ten are not exact in binary).
    o.checks.push_back(check("scaling", relative(C, C0), 1e-12));
    try {
      const qrl::Matrix6d N = qrl::nonlinear_stiffness(net, nl).C / unit;
      // LBFGS stops on its line search's round-off (≈1e-7..3e-6 relative force): the stopping
      // point depends on rounding, so the scaled run agrees with the unscaled one only to the
      // nonlinear path's own accuracy, ≈ 5e-8 (nonlinear_test.cpp); 1e-6 with margin.
      o.checks.push_back(check("NL scaling", relative(N, N0), 1e-6));
    } catch (const qrl::Error& e) {
      o.checks.push_back(not_run("NL scaling", e.what()));
    }
    if (s.m != 1 || s.cL != 1) {
      qrl::DynamicOptions d = dyn;
      d.bond_stiffness = s.cL;
      d.mass = s.m;
      try {
        const qrl::DynamicResult D = qrl::dynamic_stiffness(net, d);
        // dt ∝ √(m/c_L), β ∝ √(c_L·m): the scaled trajectory is the same in reduced variables up
        // to one rounding of each parameter per step, and stops at the same step.
        o.checks.push_back(check("dyn scaling", relative(D.C / unit, D0.C), 1e-9,
                                 fmt::format("{} vs {} steps", D.total_steps, D0.total_steps)));
      } catch (const qrl::Error& e) {
        o.checks.push_back(not_run("dyn scaling", e.what()));
      }
    }
    settle(o);
    out.push_back(o);
  }
}

// ---------------------------------------------------------------------------------------------

std::string checks_text(const Outcome& o) {
  std::string s;
  for (const auto& c : o.checks) {
    if (!s.empty()) s += "; ";
    if (!c.ran) {
      s += c.name + " n/a [" + one_line(c.note, 200) + "]";
      continue;
    }
    s += c.name + " " + sci(c.value) + " (≤ " + sci(c.bound, 0) + ")";
    if (!c.ok()) s += " **FAIL**";
    if (!c.note.empty()) s += " [" + one_line(c.note) + "]";
  }
  return s.empty() ? "–" : s;
}

std::string row_text(const Outcome& o) {
  return "| " + o.group + " | " + o.name + " | " + o.outcome + " | " +
         (std::isnan(o.C11) ? "–" : fmt::format("{:.6g}", o.C11)) + " | " +
         (std::isnan(o.nu) ? "–" : fmt::format("{:.4f}", o.nu)) + " | " +
         (std::isnan(o.eta) ? "–" : fmt::format("{:.4f}", o.eta)) + " | " + sci(o.residual) +
         " | " + sci(o.rcond) + " | " + sci(o.kappa) + " | " + checks_text(o) + " | " +
         (o.message.empty() ? "" : one_line(o.message)) + " |";
}

std::string markdown(const Context& ctx, const std::vector<Outcome>& rows,
                     const std::vector<Threshold>& thresholds, const std::string& command) {
  std::ostringstream md;
  md << "# Stiff and extreme cases of the static stiffness\n\n"
     << "Generated by `" << command << "` (tools/qrl_extreme.cpp; the same cases are asserted, at "
     << "N = 3–4, by tests/studies/extreme_cases_test.cpp). Lattice: N = " << ctx.cells
     << " cells (" << 4 * ctx.cells * ctx.cells * ctx.cells << " particles), realization 0 of seed "
     << ctx.seed << ", k_dev = 0.67, a_cut = 1.9 d unless stated; static with CHOLMOD.\n\n"
     << "Columns: **C11** in c_L/d; **ν** = C12/(C11 + C12), **η** = 2·C44/(C11 − C12) (cubic "
        "averages); **residual** ‖HU − Ξ‖/‖Ξ‖; **rcond** CHOLMOD's reciprocal condition "
        "estimate (min/max diagonal of L, squared); **κ(H)** the exact condition number of H "
        "(dense eigenvalues, particle 0 removed). **Checks**: agreement max|C − C_check| / "
        "max|C_check| and (its bound):\n"
     << "- **LD** — C from H, Ξ, B assembled in long double straight from the network and a dense "
        "long-double Cholesky (src/studies/extended_precision.hpp; independent of the double "
        "assembly, CHOLMOD and CG; unit round-off 5.4e-20). Bound max(1e-12, 10·κ(H)·ε_mach·"
        "max|B|/max|C|): a backward-stable Cholesky perturbs the relaxation term ΞᵀH⁻¹Ξ by at "
        "most κ(H)·ε_mach of the Born scale.\n"
     << "- **CG** — static CG at tolerance 1e-12 (C's error is quadratic in the residual); bound "
        "max(1e-12, 10·κ(H)·ε_mach). Not run for negative stiffnesses (CG only checks curvature).\n"
     << "- **NL(LS)/NL(LBFGS)** — the nonlinear path (Ceres least squares, or LBFGS with negative "
        "stiffnesses), central differences on the paper's load cases at ε = 1e-4 and 5e-5, "
        "Richardson-extrapolated, (4·C(ε/2) − C(ε))/3, which removes the O(ε²) truncation; the "
        "plain errors at both ε are shown in brackets. Bound max(1e-7, 10·f)·max|B|/max|C|, f the "
        "largest relative residual force of the minimisations (a residual force f, relative to "
        "the force at the affine start, which is ∝ B − C, moves the stress by ≲ f·B/C); 1e-7 "
        "covers the O(ε⁴) remainder.\n"
     << "- **exact** — the closed form of the perfect FCC (conventions §7); **scaling** — C·d/c_L against "
        "the unscaled lattice (static), **NL scaling** (nonlinear LBFGS), **dyn scaling** "
        "(dynamic relaxation, one-sided ε = 1e-4, paper's dt and friction).\n\n"
     << "Outcome: **accurate** = static succeeded and every check is within its bound; "
        "**refused** = static threw (message shown); **WRONG** = accepted but a check failed.\n\n";
  md << "| group | case | outcome | C11 | ν | η | residual | rcond | κ(H) | checks | message |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& o : rows) md << row_text(o) << "\n";
  int accurate = 0, refused = 0, wrong = 0;
  double worst_ld = 0;
  std::string worst_ld_case;
  for (const auto& o : rows) {
    if (o.outcome == "accurate") ++accurate;
    else if (o.outcome == "refused") ++refused;
    else ++wrong;
    for (const auto& c : o.checks)
      if (c.name == "LD" && c.ran && c.value > worst_ld) {
        worst_ld = c.value;
        worst_ld_case = o.name;
      }
  }
  md << "\n" << rows.size() << " cases: " << accurate << " accurate, " << refused << " refused, "
     << wrong << " wrong. Largest disagreement of an accepted C with the long-double computation: "
     << sci(worst_ld) << " (" << worst_ld_case << ").\n\n"
     << "Notes (measured with the defaults: N = 4, seed 1):\n"
     << "- **No relaxation (k_dev = 0, 1e-9).** Static recognises Ξ below its threshold and "
        "returns the Born term, exact to round-off. The nonlinear path refuses these lattices: "
        "its acceptance test compares the final residual force with the force at the affine "
        "start, which is itself round-off (k_dev = 0) or far below the energy's resolution "
        "(k_dev = 1e-9), so it can never fall by the required 1e-5. A refusal, not a wrong "
        "answer, but a spurious one.\n"
     << "- **Stiff angle springs.** Static stays accurate up to c_phi0 = 1e6 (κ(H) ≈ 3.5e6, "
        "rcond ≈ 6e-7, agreement with long double ≈ 4e-12, far inside κ·ε_mach·B/C ≈ 2e-6). "
        "ν → −1: angle springs resist shape change, not dilation. The nonlinear path's O(ε²) "
        "error has a coefficient that grows with c_phi0 (1.4e-4 at ε = 1e-4 for c_phi0 = 1e6, "
        "not 1e-8): it is truncation — halving ε divides it by 4 and Richardson extrapolation "
        "removes it. The dynamic path (a cross-check, not part of the outcome) takes the paper's "
        "time step from the bond stiffness alone: at c_phi0 = 1e3 and 1e6 the angle springs' "
        "frequencies are not resolved and the run oscillates without converging (the stress "
        "stays finite — angles are bounded — so it ends as \"did not converge\" at the step "
        "limit, with advice to raise the limit, instead of naming the time step).\n"
     << "- **Negative c_phi0.** C loses positive definiteness slightly before H does (table "
        "below), and static refuses both with different messages; between the two thresholds the "
        "answer would be a C with a negative eigenvalue. Accurate right up to the threshold "
        "(0.999999·c_C*: long-double agreement ≈ 1e-14). c_H* and c_C* move towards zero as N "
        "grows: larger lattices contain weaker local configurations.\n"
     << "- **Under-coordinated (a_cut < d).** Refused before any solve: a particle held by fewer "
        "than 3 springs (bonds and angle springs counted together) has a zero mode "
        "(\"fewer than 3 springs\"); otherwise CHOLMOD refuses (\"Hessian is not positive "
        "definite\").\n"
     << "- **Units.** d, c_L and m scaled by 1e±9 give C·d/c_L equal to 5e-15 (static), the "
        "nonlinear path to its own accuracy (≈5e-8), and the dynamic path to 4e-13 with the same "
        "number of steps.\n";
  md << "\n## Where the lattice turns unstable (negative c_phi0)\n\n"
     << "k_dev = 0.67, realization 0; bisection on c_phi0 (40 halvings). **c_H\\***: the least "
        "negative c_phi0 at which CHOLMOD's Cholesky of H (particle 0 removed) breaks down. "
        "**c_C\\***: the least negative c_phi0 that static_stiffness refuses (H or C not positive "
        "definite). Approaching c_H\\* from the stable side, a soft mode that couples to strain "
        "makes ΞᵀH⁻¹Ξ grow without bound, so C loses positive definiteness first (c_C\\* ≥ "
        "c_H\\*); in between, static refuses with \"the stiffness C is not positive definite\". "
        "**LD**: the long-double computation confirms both (H positive definite at 0.999·c_H\\*, "
        "not at 1.001·c_H\\*; C's smallest eigenvalue positive at 0.999·c_C\\*, not at "
        "1.001·c_C\\*; dense, N ≤ 4 only).\n\n"
     << "| L_min | N | particles | c_H* (c_L d²) | c_C* (c_L d²) | LD | ν at 0.99·c_C* | note |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& t : thresholds)
    md << "| " << t.lmin << " d | " << t.cells << " | " << 4 * t.cells * t.cells * t.cells << " | "
       << (std::isnan(t.hessian) ? "–" : fmt::format("{:.7g}", t.hessian)) << " | "
       << (std::isnan(t.stiffness) ? "–" : fmt::format("{:.7g}", t.stiffness)) << " | "
       << (t.ld.empty() ? "–" : t.ld) << " | "
       << (std::isnan(t.nu_near) ? "–" : fmt::format("{:.4f}", t.nu_near)) << " | " << t.note
       << " |\n";
  return md.str();
}

// Stiffness contrast: every 10th bond, or a stiff spherical inclusion, × R. Outcome from the
// default solver (automatic, starting with CG even at this size); checks: each static solver
// against the long-double spring sum (accepted ⇒ within the promise; refused ⇒ n/a with its
// reason), and the cross-checks on the measured entries.
void contrast_cases(const Context& ctx, std::vector<Outcome>& out) {
  const qrl::Network base = qrl::make_quasi_random_network(lattice(ctx, 0.67), 0);
  const double promise = qrl::promised_relative_error(qrl::StaticOptions{});
  for (const bool inclusion : {false, true}) {
    for (const double R : {1e2, 1e4, 1e6, 1e8, 1e10, 1e12}) {
      const qrl::Network net = inclusion ? qrl::internal::with_stiff_inclusion(base, R, 0.25)
                                         : qrl::internal::with_every_nth_bond_stiffened(base, R, 10);
      const std::string name = fmt::format("{} × {:g}", inclusion ? "inclusion (r = L/4)" : "every 10th bond", R);
      ctx.progress("contrast: " + name);
      Outcome o;
      o.group = "contrast";
      o.name = name;
      qrl::StaticOptions automatic;
      automatic.cg_min_unknowns = 0;
      const Solved s = solve(net, automatic);
      const auto ld = qrl::internal::extended_precision_stiffness(net);
      // The reference's own error: (4·ε_LD·R)² from its assembly plus its Cholesky's, far below
      // 10·ε_LD·R (ε_LD = 5.4e-20), which the bound adds to the promise.
      const double bound = promise + 10 * 5.4e-20 * R;
      if (s.ok) {
        describe(o, s.result);
        o.message = "error estimate " + sci(s.result.diagnostics.error_estimate) + ", solver " +
                    s.result.diagnostics.solver + (s.result.diagnostics.fallback.empty() ? "" : " (fell back from CG)");
        o.checks.push_back(check("auto", relative(s.result.C, ld.C_spring_sum), bound));
      } else {
        o.outcome = "refused";
        o.message = s.error_kind + ": " + s.message;
      }
      for (const auto solver : {qrl::LinearSolver::cholmod, qrl::LinearSolver::cg}) {
        qrl::StaticOptions opt;
        opt.solver = solver;
        const std::string label = solver == qrl::LinearSolver::cg ? "CG" : "CHOLMOD";
        const Solved one = solve(net, opt);
        if (one.ok)
          o.checks.push_back(check(label, relative(one.result.C, ld.C_spring_sum), bound));
        else
          o.checks.push_back(not_run(label, one.error_kind + ": " + one.message));
      }
      const qrl::Matrix6d exact = cubic_part(ld.C_spring_sum);
      try {  // one-sided ε = 1e-4: bound 3·ε, as for the other dynamic rows
        qrl::DynamicOptions d;
        d.max_steps = 20000;
        const qrl::DynamicResult r = qrl::dynamic_stiffness(net, d);
        o.checks.push_back(check("dyn", relative(r.C, exact), 3 * d.strain, fmt::format("{} steps", r.total_steps)));
      } catch (const qrl::Error& e) {
        o.checks.push_back(not_run("dyn", e.what()));
      }
      try {  // central differences at ε = 1e-4: O(ε²) ≈ 1e-8 of C, 1e-6 with margin
        const qrl::NonlinearResult r = qrl::nonlinear_stiffness(net, qrl::NonlinearOptions{});
        o.checks.push_back(check("NL", relative(r.C, exact), 1e-6));
      } catch (const qrl::Error& e) {
        o.checks.push_back(not_run("NL", e.what()));
      }
      if (s.ok) settle(o);
      out.push_back(o);
    }
  }
}

int run(int argc, char** argv) {
  Context ctx;
  qrl::internal::NumberOptions numbers;
  std::string markdown_file, bisect_list = "4,5,6";
  CLI::App app{"qrl-extreme: stiff and extreme cases of the static stiffness, each solved "
               "accurately (with diagnostics and independent checks) or refused; a markdown "
               "report"};
  app.set_help_flag("-h,--help", "Print this help and exit");
  numbers.add_int(app, "--cells", ctx.cells, "cells per side of the case lattices (dense long-double check: keep small)", "integer 3..5", 3, 5, false);
  numbers.add_uint64(app, "--seed", ctx.seed, "random seed (realization 0)", false);
  app.add_option("--bisect-cells", bisect_list, "comma-separated N for the stability bisection")->capture_default_str();
  app.add_option("--markdown", markdown_file, "write the report to FILE");
  app.add_flag("-q,--quiet", ctx.quiet, "no progress on stderr");
  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-extreme",
                                                          qrl::internal::kSeeHelp))
    return *stop;
  qrl::internal::check_file_options(app, {}, {"--markdown"});
  numbers.convert();
  std::vector<int> bisect_cells;
  {
    std::stringstream in(bisect_list);
    std::string item;
    while (std::getline(in, item, ',')) {
      const long long n = qrl::internal::parse_integer("--bisect-cells", item, "integers 3..8");
      if (n < 3 || n > 8) throw qrl::InvalidInput("--bisect-cells: " + item + " is out of range: allowed is 3..8");
      bisect_cells.push_back(static_cast<int>(n));
    }
  }
  if (std::find(bisect_cells.begin(), bisect_cells.end(), ctx.cells) == bisect_cells.end())
    bisect_cells.insert(bisect_cells.begin(), ctx.cells);
  {
    // The largest case: the bisection's largest N, by CHOLMOD, with negative angle springs.
    qrl::QrlParameters largest = lattice(ctx, 0.67, -0.11, 1.0);
    largest.cells = *std::max_element(bisect_cells.begin(), bisect_cells.end());
    qrl::StaticOptions sizing;
    sizing.solver = qrl::LinearSolver::cholmod;
    qrl::internal::require_memory(qrl::internal::lattice_memory_case(largest, "static", sizing, 1, 1),
                                  "N = " + std::to_string(largest.cells));
  }
  ctx.progress = [&ctx](const std::string& line) {
    if (!ctx.quiet) std::cerr << "qrl-extreme: " << line << std::endl;
  };
  std::string command = "qrl-extreme";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];

  std::vector<Outcome> rows;
  std::vector<Threshold> thresholds;
  size_t shown = 0;
  auto show = [&] {
    for (; shown < rows.size(); ++shown) ctx.progress(row_text(rows[shown]));
  };
  kdev_cases(ctx, rows);
  show();
  stiff_angle_cases(ctx, rows);
  show();
  negative_angle_cases(ctx, bisect_cells, rows, thresholds);
  show();
  cutoff_cases(ctx, rows);
  show();
  scaling_cases(ctx, rows);
  show();
  contrast_cases(ctx, rows);
  show();
  const std::string md = markdown(ctx, rows, thresholds, command);
  std::cout << md;
  if (!markdown_file.empty())
    qrl::internal::write_file_atomically(markdown_file, [&](std::ostream& out) { out << md; });
  int wrong = 0;
  for (const auto& o : rows)
    if (o.outcome != "accurate" && o.outcome != "refused") ++wrong;
  if (wrong > 0) std::cerr << "qrl-extreme: " << wrong << " case(s) solved wrong (see the table)\n";
  return wrong > 0 ? 5 : 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-extreme", run, argc, argv); }
