#include "studies/convergence_study.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/text.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// CPU time of the whole process (all threads), seconds: on a shared machine less disturbed by
// other jobs than the wall clock (with one thread, equal to it on an idle machine).
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The rows' texts are read back by qrl-convergence --from-csv and compared across runs, so their
// formats are fixed here (printf_text, common/text.hpp).
// The wall and CPU time of one call, from construction to stop(), written into its row.
class Timer {
 public:
  void stop(ConvergenceRow& row) const {
    row.wall = seconds_since(start_);
    row.cpu = cpu_seconds() - cpu_start_;
  }

 private:
  Clock::time_point start_ = Clock::now();
  double cpu_start_ = cpu_seconds();
};

std::string tolerance_setting(double tolerance) { return printf_text("tol=%.0e", tolerance); }

// The index of the latest checkpoint of run r at or before step s.
size_t at_step(const DynamicRunHistory& r, long s) {
  auto it = std::upper_bound(r.points.begin(), r.points.end(), s,
                             [](long step, const DynamicCheckpoint& c) { return step < c.step; });
  return it == r.points.begin() ? 0 : static_cast<size_t>(it - r.points.begin() - 1);
}

class Study {
 public:
  explicit Study(const ConvergenceOptions& options) : o_(options) { result_.options = options; }

  ConvergenceStudy run() {
    auto t = Clock::now();
    const Network net = make_quasi_random_network(o_.lattice, 0);
    result_.particles = net.particle_count();
    result_.bonds = static_cast<long>(net.bonds().size());
    result_.angles = static_cast<long>(net.angles().size());
    say(printf_text("N = %d: %ld particles, %ld bonds, %ld angle springs (generated in %.2f s)",
             o_.lattice.cells, result_.particles, result_.bonds, result_.angles,
             seconds_since(t)));
    probe_preconditioners();
    reference(net);
    const ConvergenceCubic ref = result_.rows.front().C;
    // The CG sweep (with a CHOLMOD reference also at the CG reference tolerance, as a check of
    // the reference itself).
    std::vector<double> sweep = o_.cg_tolerances;
    if (o_.reference == ConvergenceReference::cholmod &&
        std::find(sweep.begin(), sweep.end(), o_.reference_cg_tolerance) == sweep.end())
      sweep.push_back(o_.reference_cg_tolerance);
    for (CgPreconditioner pre : o_.preconditioners)
      for (double tol : sweep)
        result_.rows.push_back(static_row(net, std::string("static-cg-") + to_string(pre),
                                          tolerance_setting(tol), cg_options(tol, pre)));
    if (o_.dynamic) dynamic_routes(net);
    if (o_.nonlinear) nonlinear_route(net);
    for (auto& r : result_.rows) compare_with_reference(r, ref);
    return result_;
  }

 private:
  void say(const std::string& line) const {
    if (o_.progress) o_.progress(line);
  }

  StaticOptions cg_options(double tolerance, CgPreconditioner pre) const {
    StaticOptions o;
    o.components = Components::cubic;
    o.solver = LinearSolver::cg;
    o.cg_tolerance = tolerance;
    o.cg_preconditioner = pre;
    // cg_max_iterations stays at its default: a failing CG costs O(k³) in block_cg's condition
    // estimate (a dense k×k Lanczos matrix, k = iterations), so a much larger limit would hang
    // rather than fail.
    return o;
  }

  // Unknown or unusable preconditioners are refused by static_stiffness only when CG runs: probe
  // each on a small lattice before the (possibly long) reference.
  void probe_preconditioners() const {
    QrlParameters small = o_.lattice;
    small.cells = 3;
    small.a_cut = 1.9;
    small.L_min = std::min(small.L_min, small.a_cut);
    const Network probe = make_quasi_random_network(small, 0);
    for (CgPreconditioner pre : o_.preconditioners) {
      try {
        static_stiffness(probe, cg_options(1e-2, pre));
      } catch (const InvalidInput& e) {
        throw InvalidInput(std::string("--cg-preconditioners: ") + e.what());
      } catch (const Error&) {
        // an unstable or unconverged probe says nothing about the preconditioner
      }
    }
  }

  // The reference (its row is compared with itself).
  void reference(const Network& net) {
    const bool cholmod = o_.reference == ConvergenceReference::cholmod;
    StaticOptions o = cg_options(o_.reference_cg_tolerance, o_.preconditioners.front());
    if (cholmod) o.solver = LinearSolver::cholmod;
    ConvergenceRow row =
        static_row(net, cholmod ? std::string("static-cholmod")
                                : std::string("static-cg-") + to_string(o_.preconditioners.front()),
                   cholmod ? std::string("reference")
                           : tolerance_setting(o_.reference_cg_tolerance) + " (reference)",
                   o);
    if (row.detail.rfind("failed", 0) == 0)
      throw SolverFailure("the reference failed: " + row.detail);
    row.is_reference = true;
    result_.rows.push_back(row);
  }

  ConvergenceRow static_row(const Network& net, const std::string& method,
                            const std::string& setting, const StaticOptions& o) const {
    ConvergenceRow row;
    row.method = method;
    row.setting = setting;
    const Timer timer;
    try {
      const StiffnessResult r = static_stiffness(net, o);
      timer.stop(row);
      row.C = {r.paper.C11, r.paper.C12, r.paper.C44};
      const auto& d = r.diagnostics;
      row.detail = printf_text("residual %.2e; ", d.residual) +
                   (d.solver == "cg" ? printf_text("%d iterations", d.iterations)
                                     : printf_text("rcond %.2e, factor nnz %ld", d.rcond, d.factor_nonzeros));
    } catch (const SolverFailure& e) {
      timer.stop(row);
      row.detail = std::string("failed: ") + e.what();
    }
    say(printf_text("%s %s: %.3f s (cpu %.3f s), %s", method.c_str(), setting.c_str(), row.wall, row.cpu,
             row.detail.c_str()));
    return row;
  }

  struct DynamicCall {
    std::vector<DynamicRunHistory> runs;
    std::string failure;  // "" when every run converged
  };

  DynamicCall dynamic_call(const Network& net, double eps, bool central) const {
    std::vector<DynamicCheckpoint> history;
    std::vector<double> cpu;
    const double cpu0 = cpu_seconds();
    DynamicOptions o;
    o.bond_stiffness = o_.lattice.c_L;
    o.dmin_over_d = 1.0 - o_.lattice.kdev;
    o.strain = eps;
    o.central_differences = central;
    o.tolerance = o_.dynamic_tolerance;
    o.max_steps = o_.max_steps;
    o.checkpoint_interval = o_.checkpoint_interval;
    o.checkpoint = [&history, &cpu, cpu0](const DynamicCheckpoint& c) {
      history.push_back(c);
      cpu.push_back(cpu_seconds() - cpu0);
    };
    o.progress = o_.progress;
    DynamicCall call;
    try {
      const DynamicResult r = dynamic_stiffness(net, o);
      say(printf_text("dynamic eps %g%s: %ld steps in %.2f s (dt %.5g, friction %.5g)", eps,
               central ? " central" : " one-sided", r.total_steps, r.wall_seconds, r.time_step,
               r.friction));
    } catch (const SolverFailure& e) {
      call.failure = e.what();
      say(std::string("dynamic failed (its checkpoints so far are kept): ") + call.failure);
    }
    call.runs = split_runs(history, cpu);
    return call;
  }

  // The series of one estimate from the runs e1 and e6 (indices into call.runs); one
  // "incomplete" row when the call failed before they all ran.
  void add_dynamic(const std::string& method, const DynamicCall& call, const std::vector<int>& e1,
                   const std::vector<int>& e6, const std::string& note) {
    std::vector<const DynamicRunHistory*> r1, r6;
    for (int i : e1)
      if (i < static_cast<int>(call.runs.size())) r1.push_back(&call.runs[static_cast<size_t>(i)]);
    for (int i : e6)
      if (i < static_cast<int>(call.runs.size())) r6.push_back(&call.runs[static_cast<size_t>(i)]);
    if (r1.size() != e1.size() || r6.size() != e6.size()) {
      ConvergenceRow row;
      row.method = method;
      row.setting = "incomplete";
      row.detail = "failed: " + call.failure;
      result_.rows.push_back(row);
      return;
    }
    for (const auto& s : dynamic_series(r1, r6)) {
      ConvergenceRow row;
      row.method = method;
      row.setting = printf_text("steps=%ld", s.step);
      row.wall = s.wall;
      row.cpu = s.cpu;
      row.C = s.C;
      if (s.all_stopped) {
        row.setting += " (converged)";
        row.detail = call.failure.empty() ? note : "failed: " + call.failure;
      }
      result_.rows.push_back(row);
    }
    result_.dynamic_methods.push_back(method);
  }

  void dynamic_routes(const Network& net) {
    const double strain = o_.strain, tol = o_.dynamic_tolerance;
    say(printf_text("dynamic relaxation, central differences at eps = +-%g", strain));
    const DynamicCall central = dynamic_call(net, strain, true);
    // Runs in call order: e1+, e1-, e6+, e6-.
    add_dynamic(printf_text("dynamic-central-eps%g", strain), central, {0, 1}, {2, 3},
                printf_text("central differences, eps = +-%g, tolerance %g", strain, tol));
    add_dynamic(printf_text("dynamic-onesided-eps%g", strain), central, {0}, {2},
                printf_text("one-sided (the +eps runs of the central call), eps = %g", strain));
    for (double eps : o_.small_strains) {
      say(printf_text("dynamic relaxation, one-sided at eps = %g", eps));
      add_dynamic(printf_text("dynamic-onesided-eps%g", eps), dynamic_call(net, eps, false), {0}, {1},
                  printf_text("one-sided, eps = %g, tolerance %g", eps, tol));
    }
  }

  // Ceres at its defaults.
  void nonlinear_route(const Network& net) {
    say("nonlinear (Ceres, defaults)");
    ConvergenceRow row;
    row.method = "nonlinear";
    NonlinearOptions o;
    row.setting = printf_text("defaults (automatic formulation; eps %g; gradient tol %g)", o.strain,
                       o.gradient_tolerance);
    const Timer timer;
    try {
      const NonlinearResult r = nonlinear_stiffness(net, o);
      timer.stop(row);
      // The paper's constants of its cubic tensor (LoadCases::paper).
      row.C = {r.C(0, 0), r.C(0, 1), r.C(3, 3)};
      int iterations = 0;
      double force = 0;
      for (const auto& s : r.solves) {
        iterations += s.iterations;
        force = std::max(force, s.relative_force);
      }
      row.detail = printf_text("%s: %d iterations, largest relative residual force %.2e, own error estimate %.2e",
                        r.formulation.c_str(), iterations, force, r.error_estimate);
    } catch (const Error& e) {
      timer.stop(row);
      row.detail = std::string("failed: ") + e.what();
    }
    say(printf_text("nonlinear: %.2f s, %s", row.wall, row.detail.c_str()));
    result_.rows.push_back(row);
  }

  const ConvergenceOptions& o_;
  ConvergenceStudy result_;
};

}  // namespace

void compare_with_reference(ConvergenceRow& row, const ConvergenceCubic& ref) {
  auto rel = [](double v, double r) { return std::abs(v - r) / std::abs(r); };
  row.err11 = rel(row.C.C11, ref.C11);
  row.err12 = rel(row.C.C12, ref.C12);
  row.err44 = rel(row.C.C44, ref.C44);
  row.max_err = std::max({row.err11, row.err12, row.err44});
  if (std::isnan(row.err11) || std::isnan(row.err12) || std::isnan(row.err44)) row.max_err = kNaN;
}

ConvergenceStudy run_convergence_study(const ConvergenceOptions& options) {
  validate(options.lattice);
  if (options.preconditioners.empty()) throw InvalidInput("no CG preconditioner given");
  return Study(options).run();
}

std::vector<DynamicRunHistory> split_runs(const std::vector<DynamicCheckpoint>& history,
                                          const std::vector<double>& cpu) {
  std::vector<DynamicRunHistory> runs;
  for (size_t k = 0; k < history.size(); ++k) {
    const auto& c = history[k];
    if (runs.empty() || c.step == 0 || c.voigt != runs.back().voigt ||
        c.strain != runs.back().strain) {
      DynamicRunHistory r;
      r.voigt = c.voigt;
      r.strain = c.strain;
      r.start_wall = runs.empty() ? 0.0 : runs.back().points.back().wall_seconds;
      r.start_cpu = runs.empty() ? 0.0 : runs.back().cpu.back();
      runs.push_back(r);
    }
    runs.back().points.push_back(c);
    runs.back().cpu.push_back(cpu[k]);
  }
  return runs;
}

std::vector<DynamicSample> dynamic_series(const std::vector<const DynamicRunHistory*>& e1,
                                          const std::vector<const DynamicRunHistory*>& e6) {
  std::vector<long> steps;
  long last = 0;
  for (const auto* group : {&e1, &e6})
    for (const DynamicRunHistory* r : *group) {
      for (const auto& c : r->points) steps.push_back(c.step);
      last = std::max(last, r->points.back().step);
    }
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  std::vector<DynamicSample> out;
  for (long s : steps) {
    DynamicSample d;
    d.step = s;
    // The mean column of a group cut at step s; adds the group's time up to there to d.
    auto column = [&d, s](const std::vector<const DynamicRunHistory*>& group) {
      Vector6d sum = Vector6d::Zero();
      for (const DynamicRunHistory* r : group) {
        const size_t k = at_step(*r, s);
        sum += r->points[k].column / static_cast<double>(group.size());
        d.wall += r->points[k].wall_seconds - r->start_wall;
        d.cpu += r->cpu[k] - r->start_cpu;
      }
      return sum;
    };
    const Vector6d col1 = column(e1);
    const Vector6d col6 = column(e6);
    d.C = {col1(0), 0.5 * (col1(1) + col1(2)), col6(5)};
    d.all_stopped = s >= last;
    out.push_back(d);
  }
  return out;
}

double time_to_stay_below(const std::vector<const ConvergenceRow*>& series, double threshold,
                          bool cpu) {
  double t = kNaN;
  for (const ConvergenceRow* r : series) {
    if (r->max_err <= threshold) {
      if (std::isnan(t)) t = cpu ? r->cpu : r->wall;
    } else {
      t = kNaN;
    }
  }
  return t;
}

double fastest_below(const std::vector<const ConvergenceRow*>& rows, double threshold, bool cpu) {
  double t = kNaN;
  for (const ConvergenceRow* r : rows) {
    const double here = cpu ? r->cpu : r->wall;
    if (r->max_err <= threshold && !(here >= t)) t = here;
  }
  return t;
}

std::vector<const ConvergenceRow*> method_series(const std::vector<ConvergenceRow>& rows,
                                                 const std::string& method, bool skip_reference) {
  std::vector<const ConvergenceRow*> s;
  for (const auto& r : rows)
    if (r.method == method && !(skip_reference && r.is_reference) && !std::isnan(r.wall))
      s.push_back(&r);
  return s;
}

ConvergenceSummary summarize(const ConvergenceStudy& study) {
  const auto& rows = study.rows;
  const bool cholmod = study.options.reference == ConvergenceReference::cholmod;
  std::vector<const ConvergenceRow*> static_candidates, cg_rows;
  for (const auto& r : rows)
    if (r.method.rfind("static", 0) == 0 && (!r.is_reference || cholmod))
      static_candidates.push_back(&r);
  std::vector<std::vector<const ConvergenceRow*>> per_preconditioner;
  for (CgPreconditioner pre : study.options.preconditioners) {
    per_preconditioner.push_back(method_series(rows, std::string("static-cg-") + to_string(pre), true));
    cg_rows.insert(cg_rows.end(), per_preconditioner.back().begin(), per_preconditioner.back().end());
  }
  ConvergenceSummary s;
  for (int clock = 0; clock < 2; ++clock) {
    s.static_1e10[clock] = fastest_below(static_candidates, 1e-10, clock == 1);
    s.cg_1e10[clock] = fastest_below(cg_rows, 1e-10, clock == 1);
  }
  for (const auto& series : per_preconditioner)
    s.per_preconditioner.push_back({fastest_below(series, 1e-10, false), fastest_below(series, 1e-10, true)});
  for (const auto& method : study.dynamic_methods) {
    ConvergenceSummary::Dynamic d;
    d.method = method;
    const auto series = method_series(rows, method, false);
    d.smallest_error = std::numeric_limits<double>::infinity();
    for (const ConvergenceRow* r : series) d.smallest_error = std::min(d.smallest_error, r->max_err);
    d.last = series.empty() ? nullptr : series.back();
    for (int clock = 0; clock < 2; ++clock) {
      d.to_1e6[clock] = time_to_stay_below(series, 1e-6, clock == 1);
      d.ratio[clock] = d.to_1e6[clock] / s.static_1e10[clock];
    }
    s.dynamic.push_back(d);
  }
  return s;
}

}  // namespace qrl::internal
