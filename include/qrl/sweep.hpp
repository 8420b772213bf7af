#pragma once
// Sweeps of one lattice parameter (k_dev, c_φ0, L_min or a_cut) with an ensemble of realizations
// at every point (run_ensemble), as in the figures of Tsaplin & Kuzkin 2018. The same seed is used
// at every point (common random numbers), so the curve is smooth in the parameter and differences
// between points are far more precise than the standard error of each.
//
// A point whose lattice is mechanically unstable (qrl::UnstableLattice) or whose solver fails
// (qrl::SolverFailure) is recorded with its message; the sweep goes on.
#include <functional>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/names.hpp"

namespace qrl {

enum class SweepParameter { kdev, cphi0, lmin, acut };

// "kdev", "cphi0", "lmin", "acut" (the option names of qrl-stiffness, without dashes).
// from_string returns false (and leaves *value alone) for any other text.
const char* to_string(SweepParameter value);
bool from_string(const std::string& text, SweepParameter* value);
template <>
std::vector<std::string> names_of<SweepParameter>();
// from_string for input: throws qrl::InvalidInput naming the text and the allowed names.
SweepParameter parse_sweep_parameter(const std::string& name);

// The lattice of one sweep point: `lattice` with the swept parameter set to `value` (and, for
// acut without angle springs, L_min lowered to it), as run_sweep solves it.
QrlParameters with_sweep_value(QrlParameters lattice, SweepParameter parameter, double value);

// What the lattices of a sweep of `values` from `base` span, for the default L_min (default_lmin):
// the smallest a_cut among them and whether any has angle springs (c_phi0 ≠ 0).
struct SweepLatticeSpan {
  double smallest_acut = 0;
  bool angle_springs = false;
};
SweepLatticeSpan sweep_lattice_span(const QrlParameters& base, SweepParameter parameter,
                                    const std::vector<double>& values);

// start, start + step, ... up to stop inclusive (within 1e-9·|step|); step ≠ 0 and of the sign
// of stop − start. Values are start + i·step (no accumulated rounding), rounded to 12 decimals.
// Throws qrl::InvalidInput otherwise or for more than 100000 values.
std::vector<double> sweep_range(double start, double stop, double step);

// The union of a range and extra values, without duplicates (|Δ| ≤ 1e-12), sorted in the
// range's direction (ascending when the range is empty or ascending).
std::vector<double> merge_sweep_values(const std::vector<double>& range,
                                       const std::vector<double>& extra);

struct SweepOptions {
  // The lattice (every parameter but the swept one), realizations, solver, threads; its progress
  // callback receives the per-realization lines, prefixed with the point.
  EnsembleOptions ensemble;
  SweepParameter parameter = SweepParameter::kdev;
  std::vector<double> values;  // strictly monotone, each valid for the lattice
  bool stop_on_unstable = false;  // stop after the first point that is not stable
  // Called (serialized) with a one-line message as each point starts and finishes; may be empty.
  std::function<void(const std::string&)> progress;

  // Checked by run_sweep before any work: false, with the reason in *why (when given), for no
  // values, values not strictly monotone, realizations < 1, threads < 0 or invalid
  // solver options. (Each value's lattice is checked as its point starts: an invalid one is
  // refused naming the point.)
  bool is_valid(std::string* why = nullptr) const;
};

enum class PointStatus { stable, unstable, failed };
// "stable", "unstable", "failed"; from_string returns false (*value untouched) for any other text.
const char* to_string(PointStatus value);
bool from_string(const std::string& text, PointStatus* value);

struct SweepPoint {
  double value = 0;
  QrlParameters lattice;  // as solved (the base with the swept parameter set)
  PointStatus status = PointStatus::stable;
  std::string message;    // why not stable ("" when stable)
  // The solvers and stability certificates of the realizations (StiffnessDiagnostics), distinct
  // values joined by '+', e.g. "cg" and "cg-curvature"; "" when not stable.
  std::string solver, stability;
  std::vector<RealizationResult> realizations;  // by index; empty when not stable
  // Over realizations (empty Statistic when not stable).
  Statistic C11, C12, C44, eta, nu, E, A_U;
  // Springs per particle: over the realizations when stable, else of realization 0 alone.
  Statistic bonds_per_particle, angles_per_particle;
  int counted_realizations = 0;  // how many realizations the spring counts are over
  double wall_seconds = 0;
};

struct SweepResult {
  SweepParameter parameter = SweepParameter::kdev;
  QrlParameters base;  // the lattice of the options (the swept parameter as given there)
  int realizations = 0;
  Components components = Components::all;
  LinearSolver solver = LinearSolver::automatic;
  std::vector<SweepPoint> points;  // in the order of the values
  double wall_seconds = 0;
};

// Names accepted by sweep_quantity: C11 C12 C44 eta nu E A_U bonds_per_particle
// angles_per_particle.
const std::vector<std::string>& sweep_quantities();
// Throws qrl::InvalidInput for an unknown name.
const Statistic& sweep_quantity(const SweepPoint& point, const std::string& name);

// Throws qrl::InvalidInput if the values are empty, not strictly monotone or any point's lattice
// is invalid (before anything is solved). With no angle springs (c_φ0 = 0), an a_cut sweep lowers
// L_min to a_cut where it would exceed it (L_min has no effect then).
SweepResult run_sweep(const SweepOptions& options);

}  // namespace qrl
