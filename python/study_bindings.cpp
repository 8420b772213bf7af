// The studies as functions returning dicts of numpy arrays (not files): ensemble over
// realizations (worker threads, results placed by realization index, so thread-count
// independent), one-parameter sweeps, and calibration to target moduli. Each releases the GIL;
// Ctrl-C stops it (the realizations under way on other workers stop at their next check).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "interrupt.hpp"
#include "qrl/calibration.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/sweep.hpp"

namespace qrl::python {

namespace {

py::dict lattice_dict(const QrlParameters& p) {
  py::dict d;
  d["cells"] = p.cells, d["kdev"] = p.kdev, d["seed"] = p.seed, d["acut"] = p.a_cut;
  d["cphi0"] = p.c_phi0, d["lmin"] = p.L_min, d["cL"] = p.c_L, d["d"] = p.d;
  return d;
}

// (count, 6, 6) from one C per item.
template <class Items, class GetC>
RealArray matrices(const Items& items, GetC get) {
  RealArray out({static_cast<py::ssize_t>(items.size()), py::ssize_t{6}, py::ssize_t{6}});
  double* p = out.mutable_data();
  for (const auto& item : items) {
    const Matrix6d C = get(item);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) *p++ = C(i, j);
  }
  return out;
}

py::dict ensemble_dict(const EnsembleResult& r) {
  py::dict d;
  const auto& runs = r.realizations;
  d["C"] = matrices(runs, [](const RealizationResult& one) { return one.stiffness.C; });
  d["C_mean"] = matrix6_array(r.stiffness_mean);
  py::dict values, mean, std, sem;
  std::vector<std::vector<NamedValue>> named;  // per realization, in the order of r.names
  for (const auto& one : runs) named.push_back(named_values(one.moduli));
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    std::vector<double> samples;
    for (const auto& one : named) samples.push_back(one[k].value);
    values[r.names[k].c_str()] = vector_array(samples);
    mean[r.names[k].c_str()] = r.statistics[k].mean;
    std[r.names[k].c_str()] = r.statistics[k].std;
    sem[r.names[k].c_str()] = r.statistics[k].sem;
  }
  d["values"] = values, d["mean"] = mean, d["std"] = std, d["sem"] = sem;
  std::vector<double> error;
  std::vector<long> particles, bonds, angles;
  std::vector<std::string> solver, stability;
  for (const auto& one : runs) {
    error.push_back(one.stiffness.diagnostics.error_estimate);
    particles.push_back(one.particles), bonds.push_back(one.bonds), angles.push_back(one.angles);
    solver.push_back(one.stiffness.diagnostics.solver);
    stability.push_back(to_string(one.stiffness.diagnostics.stability));
  }
  d["error_estimate"] = vector_array(error);
  d["particles"] = py::array(py::cast(particles)), d["bonds"] = py::array(py::cast(bonds));
  d["angles"] = py::array(py::cast(angles));
  d["solver"] = solver, d["stability"] = stability;
  d["wall_seconds"] = r.wall_seconds;
  return d;
}

py::dict sweep_dict(const SweepResult& r) {
  py::dict d;
  d["parameter"] = to_string(r.parameter);
  d["base"] = lattice_dict(r.base);
  d["realizations"] = r.realizations;
  std::vector<double> values;
  std::vector<std::string> status, message, solver, stability;
  for (const SweepPoint& p : r.points) {
    values.push_back(p.value);
    status.emplace_back(to_string(p.status));
    message.push_back(p.message), solver.push_back(p.solver), stability.push_back(p.stability);
  }
  d["values"] = vector_array(values);
  d["status"] = status, d["message"] = message, d["solver"] = solver, d["stability"] = stability;
  py::dict mean, std, sem;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const std::string& q : sweep_quantities()) {
    std::vector<double> m, s, e;
    for (const SweepPoint& p : r.points) {
      // A point that is not stable has no moduli (its spring counts are of realization 0).
      const bool known = p.status == PointStatus::stable || q.find("per_particle") != std::string::npos;
      const Statistic& value = sweep_quantity(p, q);
      m.push_back(known ? value.mean : nan), s.push_back(known ? value.std : nan);
      e.push_back(known ? value.sem : nan);
    }
    mean[q.c_str()] = vector_array(m), std[q.c_str()] = vector_array(s), sem[q.c_str()] = vector_array(e);
  }
  d["mean"] = mean, d["std"] = std, d["sem"] = sem;
  d["C_mean"] = matrices(r.points, [nan](const SweepPoint& p) {
    if (p.realizations.empty()) return Matrix6d::Constant(nan).eval();
    Matrix6d sum = Matrix6d::Zero();
    for (const auto& one : p.realizations) sum += one.stiffness.C;
    return (sum / static_cast<double>(p.realizations.size())).eval();
  });
  d["wall_seconds"] = r.wall_seconds;
  return d;
}

py::dict calibration_dict(const CalibrationResult& r, const StaticOptions& solver) {
  py::dict d;
  d["lattice"] = lattice_dict(r.lattice);
  d["realizations"] = r.realizations;
  d["branch"] = r.branch, d["kdev_rule"] = r.kdev_rule;
  d["eta"] = statistic_dict(r.eta), d["nu"] = statistic_dict(r.nu), d["E"] = statistic_dict(r.E);
  d["nu0"] = r.nu0, d["E_unit"] = r.E_unit, d["converged"] = r.converged;
  d["command"] = stiffness_command(r, solver);
  py::list evaluations;
  for (const CalibrationEvaluation& e : r.evaluations) {
    py::dict one;
    one["stage"] = e.stage, one["lattice"] = lattice_dict(e.lattice), one["stable"] = e.stable;
    one["message"] = e.message, one["eta"] = statistic_dict(e.eta), one["nu"] = statistic_dict(e.nu);
    one["E"] = statistic_dict(e.E), one["angles_per_particle"] = e.angles_per_particle;
    one["stability"] = e.stability, one["seconds"] = e.seconds;
    evaluations.append(one);
  }
  d["evaluations"] = evaluations;
  d["wall_seconds"] = r.wall_seconds;
  return d;
}

int threads_from(int threads) {
  if (threads < 0)
    throw InvalidInput("threads = " + std::to_string(threads) + ", expected >= 0 (0: all cores)");
  return threads;
}

void bind_ensemble(py::module_& m) {
  m.def(
      "ensemble",
      [](int realizations, int threads, int cells, double kdev, const py::int_& seed, double acut,
         double cphi0, std::optional<double> lmin, double cL, double d, const std::string& solver,
         double cg_tol, const std::string& components, const std::string& cg_preconditioner,
         const std::string& ordering, int cg_max_iterations) {
        EnsembleOptions o;
        o.lattice = lattice_from(cells, kdev, seed, acut, cphi0, lmin, cL, d);
        o.realizations = realizations, o.threads = threads_from(threads);
        o.solver = static_options_from(solver, cg_tol, components, cg_preconditioner, ordering,
                                       cg_max_iterations);
        const EnsembleResult r = interruptible([&](const InterruptCheck& check) {
          o.solver.interrupt = check;
          return run_ensemble(o);
        });
        return ensemble_dict(r);
      },
      py::arg("realizations") = 10, py::arg("threads") = 0, QRL_PY_LATTICE_ARGS, QRL_PY_SOLVER_ARGS,
      (std::string(R"doc(
Static C of `realizations` quasi-random lattices (realization r of `seed`), as
`qrl-stiffness --realizations R`: generated, connected and solved in parallel. The numbers do not
depend on `threads`. Releases the GIL; Ctrl-C stops it.

realizations       >= 1; default 10
threads            worker threads in all (0: all cores); default 0
)doc") + kLatticeArgsDoc + kSolverArgsDoc + R"doc(
Returns a dict: C (R, 6, 6), C_mean (6, 6), values {name: (R,) array} and mean / std / sem
{name: float} for C11 C12 C44 eta E nu K_V G_V K_R G_R K_H G_H E_H nu_H A_U (units of C = cL/d),
error_estimate (R,), particles, bonds, angles (R,), solver and stability (lists), wall_seconds.
)doc").c_str());

}

void bind_sweep(py::module_& m) {
  m.def(
      "sweep",
      [](const std::string& parameter, const py::object& values_in, int realizations, int threads,
         bool stop_on_unstable, int cells, double kdev, const py::int_& seed, double acut,
         double cphi0, std::optional<double> lmin, double cL, double d, const std::string& solver,
         double cg_tol, const std::string& components, const std::string& cg_preconditioner,
         const std::string& ordering, int cg_max_iterations) {
        SweepOptions o;
        o.parameter = parse_sweep_parameter(parameter);
        const RealArray values = real_array(values_in, "values", {-1});
        o.values.assign(values.data(), values.data() + values.size());
        o.stop_on_unstable = stop_on_unstable;
        o.ensemble.realizations = realizations, o.ensemble.threads = threads_from(threads);
        // The swept value replaces the base's; validating the base first would refuse e.g. an
        // acut sweep below lmin's default, so only the point lattices are checked (run_sweep).
        o.ensemble.lattice.cells = cells, o.ensemble.lattice.kdev = kdev;
        o.ensemble.lattice.seed = seed_from(seed);
        o.ensemble.lattice.a_cut = acut, o.ensemble.lattice.c_phi0 = cphi0;
        o.ensemble.lattice.c_L = cL, o.ensemble.lattice.d = d;
        const SweepLatticeSpan span = sweep_lattice_span(o.ensemble.lattice, o.parameter, o.values);
        o.ensemble.lattice.L_min = lmin ? *lmin : default_lmin(span.smallest_acut, span.angle_springs);
        o.ensemble.solver = static_options_from(solver, cg_tol, components, cg_preconditioner,
                                                ordering, cg_max_iterations);
        const SweepResult r = interruptible([&](const InterruptCheck& check) {
          o.ensemble.solver.interrupt = check;
          return run_sweep(o);
        });
        return sweep_dict(r);
      },
      py::arg("parameter"), py::arg("values"), py::arg("realizations") = 10, py::arg("threads") = 0,
      py::arg("stop_on_unstable") = false, QRL_PY_LATTICE_ARGS, QRL_PY_SOLVER_ARGS,
      (std::string(R"doc(
One lattice parameter swept over `values` with an ensemble at every point, as `qrl-sweep`
(the same seed at every point: common random numbers, a smooth curve). A point that is unstable
or whose solver fails is recorded with its message and the sweep goes on. Releases the GIL;
Ctrl-C stops it.

parameter          'kdev', 'cphi0', 'lmin' or 'acut'
values             (k,) strictly monotone values of it
realizations       >= 1 per point; default 10
threads            worker threads (0: all cores); default 0
stop_on_unstable   stop after the first point that is not stable; default False
The other lattice keywords are the fixed ones (the swept one's is ignored):
)doc") + kLatticeArgsDoc + kSolverArgsDoc + R"doc(
Returns a dict: parameter, values (k,), status ('stable', 'unstable', 'failed'), message, solver,
stability (lists), mean / std / sem {q: (k,) array} for q in C11 C12 C44 eta nu E A_U
bonds_per_particle angles_per_particle (NaN where not stable; spring counts of realization 0
there), C_mean (k, 6, 6), base (the lattice), realizations, wall_seconds.
)doc").c_str());

}

void bind_calibrate(py::module_& m) {
  m.def(
      "calibrate",
      [](double nu, double E, int realizations, int threads, bool find_kdev, double nu_tolerance,
         int max_evaluations, bool require_converged, int cells, double kdev, const py::int_& seed,
         double acut, double cL, double d, const std::string& solver, double cg_tol,
         const std::string& components, const std::string& cg_preconditioner,
         const std::string& ordering, int cg_max_iterations) {
        CalibrationOptions o;
        o.lattice = lattice_from(cells, kdev, seed, acut, 0.0, std::nullopt, cL, d);
        o.target_nu = nu, o.target_E = E, o.realizations = realizations;
        o.threads = threads_from(threads), o.find_kdev = find_kdev;
        o.nu_tolerance = nu_tolerance, o.max_evaluations = max_evaluations;
        o.solver = static_options_from(solver, cg_tol, components, cg_preconditioner, ordering,
                                       cg_max_iterations);
        const CalibrationResult r = interruptible([&](const InterruptCheck& check) {
          o.solver.interrupt = check;
          return calibrate(o);
        });
        if (require_converged && !r.converged)
          throw SolverFailure("calibration did not converge to its tolerances: nu = " +
                              std::to_string(r.nu.mean) + " for the target " + std::to_string(nu) +
                              " (pass require_converged=False for the result anyway)");
        return calibration_dict(r, o.solver);
      },
      py::arg("nu"), py::arg("E") = 0.0, py::arg("realizations") = 10, py::arg("threads") = 0,
      py::arg("find_kdev") = false, py::arg("nu_tolerance") = 1e-4, py::arg("max_evaluations") = 30,
      py::arg("require_converged") = true, py::arg("cells") = QrlParameters{}.cells,
      py::arg("kdev") = QrlParameters{}.kdev, py::arg("seed") = QrlParameters{}.seed,
      py::arg("acut") = QrlParameters{}.a_cut, py::arg("cL") = QrlParameters{}.c_L, py::arg("d") = QrlParameters{}.d,
      QRL_PY_SOLVER_ARGS,
      (std::string(R"doc(
Lattice parameters for a target Poisson's ratio (and Young's modulus), as `qrl-calibrate`:
k_dev of isotropy (given, or found with find_kdev), then c_phi0 (nu below nu0 ~ 0.255) or L_min
at c_phi0 = -0.11 (nu above), then c_L for E. Releases the GIL; Ctrl-C stops it.

nu                 target Poisson's ratio, -1 < nu < 0.5 (within the reachable range)
E                  target Young's modulus in units of cL/d (0: none, cL kept); default 0
realizations       per evaluation, >= 1; default 10
threads            worker threads (0: all cores); default 0
find_kdev          find k_dev of eta = 1 in [0.5, 0.8] (else kdev as given); default False
nu_tolerance       stop when |nu - target| <= this; default 1e-4
max_evaluations    per root find; default 30
require_converged  raise qrl.SolverFailure when a root finder missed its tolerance (else
                   return with converged False); default True
cells, kdev, seed, acut, cL, d   the lattice, as quasi_random_network
)doc") + kSolverArgsDoc + R"doc(
Returns a dict: lattice {cells, kdev, seed, acut, cphi0, lmin, cL, d} (calibrated), branch
('none', 'cphi0', 'lmin'), kdev_rule, eta / nu / E {mean, std, sem} achieved, nu0, E_unit,
converged, command (the qrl-stiffness command that recomputes it), evaluations (a dict each),
realizations, wall_seconds. qrl.InvalidInput for a target outside the reachable range.
)doc").c_str());
}

}  // namespace

void bind_studies(py::module_& m) {
  bind_ensemble(m);
  bind_sweep(m);
  bind_calibrate(m);
}

}  // namespace qrl::python
