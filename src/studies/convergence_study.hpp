#pragma once
// Error against run time for one lattice, for every route to C11, C12, C44 (issue 4 §4; the
// study behind qrl-convergence). One network (realization 0 of the given lattice) is solved by
//   static-cholmod   the exact reference (sparse Cholesky), or with a CG reference CG at 1e-13;
//   static-cg-<P>    CG at the tolerances of cg_tolerances (the tool's default 1e-2 … 1e-12;
//                    with a CHOLMOD reference also at the CG reference tolerance), one series
//                    per preconditioner P;
//   dynamic-*        the paper's dynamic relaxation, sampled at checkpoints (see below);
//   nonlinear        Ceres at ±ε, at its default settings (automatic formulation: least squares
//                    for k ≥ 0, LBFGS with negative stiffnesses);
// and every result is compared with the reference: a row per (method, setting) with the wall
// time, the relative errors of C11, C12, C44 and their maximum, the CPU time and the values.
//
// Quantities. Everything uses the paper's two load cases, as static's Components::cubic does:
// C11 = C_11, C12 = mean(C_21, C_31) (from e_1), C44 = C_66 (from e_6).
//
// Times (steady clock, and the process CPU time beside it — on a shared machine the CPU time is
// the steadier measure; the network is generated before, generation is common to all methods):
//   static   the whole static_stiffness call (assembly, analysis/factorisation or CG, Born term);
//   nonlinear the whole nonlinear_stiffness call (four minimisations);
//   dynamic  an estimate "stopped after s steps": every run the estimate uses is cut at step
//            min(s, its final step), and the time is the sum of those runs' times up to there.
//            A run's time starts when the previous run of the same dynamic_stiffness call ended
//            (the first run's includes the call's setup). So for the paper's one-sided estimate
//            at step s, t(s) = t_e1(s) + t_e6(s); for central differences
//            t(s) = t_e1+(s) + t_e1−(s) + t_e6+(s) + t_e6−(s). The last row of each dynamic series
//            ("(converged)") is every run at its own convergence (DynamicOptions::tolerance),
//            i.e. what a dynamic_stiffness call returns and costs.
// Dynamic variants: "dynamic-central-eps<ε>" (±ε, error O(ε²)) and "dynamic-onesided-eps<ε>"
// (the +ε runs of the same call: the paper's method, error O(ε)) come from one
// central-differences call; each strain of small_strains adds a one-sided call
// "dynamic-onesided-eps<ε'>" (error O(ε'): ~1.1·ε' relative, measured).
//
// Time to a threshold: for a dynamic series the first time after which max_rel_err stays
// ≤ threshold (an oracle stop: a real run cannot know it; its own stop is the last row); for
// static the fastest single run with max_rel_err ≤ threshold (the reference counts when it is
// CHOLMOD, not when it is CG, whose error against itself is zero by definition). The key ratio
// t_dynamic(1e-6) / t_static(1e-10) is computed for wall and CPU time.
//
// Threads: dynamic relaxation is serial; CG multiplies in parallel above 8192 block rows and
// CHOLMOD uses the BLAS's threads. For a like-for-like comparison run with OMP_NUM_THREADS=1 and
// OPENBLAS_NUM_THREADS=1.
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "qrl/cross_checks.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::internal {

// The paper's cubic constants, in c_L/d (NaN: not measured).
struct ConvergenceCubic {
  double C11 = std::numeric_limits<double>::quiet_NaN();
  double C12 = std::numeric_limits<double>::quiet_NaN();
  double C44 = std::numeric_limits<double>::quiet_NaN();
};

// One result of one route, compared with the reference (NaN where there is nothing to say).
struct ConvergenceRow {
  std::string method;   // "static-cholmod", "static-cg-<preconditioner>", "dynamic-…", "nonlinear"
  std::string setting;  // "reference", "tol=1e-06", "steps=1200 (converged)", …
  double wall = std::numeric_limits<double>::quiet_NaN();  // seconds (see the header)
  double cpu = std::numeric_limits<double>::quiet_NaN();   // process CPU seconds, all threads
  ConvergenceCubic C;
  // |C − C_ref|/|C_ref| of each constant, and their maximum (NaN when any is NaN).
  double err11 = std::numeric_limits<double>::quiet_NaN();
  double err12 = std::numeric_limits<double>::quiet_NaN();
  double err44 = std::numeric_limits<double>::quiet_NaN();
  double max_err = std::numeric_limits<double>::quiet_NaN();
  bool is_reference = false;
  std::string detail;  // solver diagnostics, or "failed: <why>"
};

// Sets the relative errors of `row` against the reference constants.
void compare_with_reference(ConvergenceRow& row, const ConvergenceCubic& reference);

enum class ConvergenceReference {
  cholmod,  // static CHOLMOD: exact up to round-off
  cg,       // CG at reference_cg_tolerance with the first preconditioner (when CHOLMOD is too
            // costly); its own error is zero by definition, so it is no static candidate
};

struct ConvergenceOptions {
  QrlParameters lattice;  // realization 0 is solved; its c_L and k_dev set the dynamic scales
  ConvergenceReference reference = ConvergenceReference::cholmod;
  double reference_cg_tolerance = 1e-13;  // relative residual, 0 < tol < 1
  std::vector<double> cg_tolerances;      // relative residuals of the CG series, each in (0, 1)
  // One CG series each; the first is also the CG reference's. Not empty.
  std::vector<CgPreconditioner> preconditioners;
  bool dynamic = true;    // the dynamic routes
  double strain = 1e-4;   // ε of the central call (and of its one-sided half), 0 < ε ≤ 0.1
  std::vector<double> small_strains;  // one extra one-sided call each, 0 < ε ≤ 0.1
  double dynamic_tolerance = 1e-9;    // DynamicOptions::tolerance of every dynamic call
  long checkpoint_interval = 100;     // steps between dynamic samples (≥ 1)
  long max_steps = 400000;            // dynamic step limit per run
  bool nonlinear = true;  // the nonlinear (Ceres) route
  // One-line progress messages (and dynamic_stiffness's own); may be empty.
  std::function<void(const std::string&)> progress;
};

struct ConvergenceStudy {
  ConvergenceOptions options;
  long particles = 0, bonds = 0, angles = 0;  // of the network solved
  // The reference first, then static CG (per preconditioner, in tolerance order), the dynamic
  // series (in step order, i.e. time order), nonlinear; each compared with the reference.
  std::vector<ConvergenceRow> rows;
  std::vector<std::string> dynamic_methods;  // the dynamic series that have rows, in order
};

// Generates the network and runs every route. Throws qrl::InvalidInput for invalid options or a
// preconditioner static_stiffness refuses (probed on a small lattice before the reference; the
// message names qrl-convergence's --cg-preconditioners),
// qrl::SolverFailure when the reference fails, qrl::UnstableLattice when static finds the lattice
// unstable; other routes' failures become rows ("failed: …").
ConvergenceStudy run_convergence_study(const ConvergenceOptions& options);

// ---------------------------------------------------------------------------------------------
// Dynamic relaxation: the checkpoints of one dynamic_stiffness call, split into its runs.

struct DynamicRunHistory {
  int voigt = 0;       // load case J
  double strain = 0;   // signed
  double start_wall = 0, start_cpu = 0;  // seconds since the call started, when this run began
  std::vector<DynamicCheckpoint> points;  // in step order; the last one is the stop
  std::vector<double> cpu;                // CPU seconds since the call started, per point
};

// A run starts at step 0 or where the load case or the strain changes; `cpu` is the CPU time of
// each checkpoint (same length as history). A run's start is the previous run's last checkpoint.
std::vector<DynamicRunHistory> split_runs(const std::vector<DynamicCheckpoint>& history,
                                          const std::vector<double>& cpu);

// The estimate of the cubic constants from the given runs cut at step s, for every step s at
// which any of them has a checkpoint. e1 and e6: the runs of load cases e_1 and e_6 (one run
// each for one-sided, two for central: the column is then the mean of (σ(±ε) − σ0)/(±ε), i.e.
// (σ(ε) − σ(−ε))/(2ε)). wall and cpu: the sum over the runs of their seconds up to step s.
struct DynamicSample {
  long step = 0;
  double wall = 0, cpu = 0;
  ConvergenceCubic C;
  bool all_stopped = false;  // every run has reached its own stop
};
std::vector<DynamicSample> dynamic_series(const std::vector<const DynamicRunHistory*>& e1,
                                          const std::vector<const DynamicRunHistory*>& e6);

// ---------------------------------------------------------------------------------------------
// Times to a threshold (seconds of the wall clock, or of the CPU when cpu).

// First time after which every later row of the series (in time order) stays at or below the
// threshold; NaN if never.
double time_to_stay_below(const std::vector<const ConvergenceRow*>& series, double threshold,
                          bool cpu);
// Fastest single row at or below the threshold; NaN if none.
double fastest_below(const std::vector<const ConvergenceRow*>& rows, double threshold, bool cpu);

// The study's times to its thresholds: static to max_rel_err ≤ 1e-10, dynamic to ≤ 1e-6 (and
// staying there), and their ratio. Index [0] is wall time, [1] CPU time.
struct ConvergenceSummary {
  double static_1e10[2] = {0, 0};  // fastest static candidate (see the header); NaN if none
  double cg_1e10[2] = {0, 0};      // fastest CG row, any preconditioner (the reference left out)
  std::vector<std::vector<double>> per_preconditioner;  // [preconditioner][clock], CG alone
  struct Dynamic {
    std::string method;
    const ConvergenceRow* last = nullptr;  // its own stop, (converged); null without rows
    double smallest_error = 0;             // the smallest max_rel_err of the series (∞ if none)
    double to_1e6[2] = {0, 0};             // time_to_stay_below(1e-6); NaN if never
    double ratio[2] = {0, 0};              // to_1e6 / static_1e10
  };
  std::vector<Dynamic> dynamic;  // in the order of ConvergenceStudy::dynamic_methods
};
// Pointers into study.rows: the study must outlive the summary.
ConvergenceSummary summarize(const ConvergenceStudy& study);

// The rows of one method with a time, in row order; without the reference when skip_reference.
std::vector<const ConvergenceRow*> method_series(const std::vector<ConvergenceRow>& rows,
                                                 const std::string& method, bool skip_reference);

}  // namespace qrl::internal
