// The two independent cross-checks of static_stiffness: dynamic relaxation (the paper's method)
// and nonlinear minimisation (Ceres). Both return dicts of numpy arrays; with load_cases="paper"
// only columns 1 and 6 are measured and the other entries of "C" are NaN (nothing invented).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "interrupt.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/network.hpp"

namespace qrl::python {

namespace {

LoadCases load_cases_from(const std::string& text) {
  return option_from<LoadCases>(text, "load_cases", "'paper', 'all'");
}

// "C": the full symmetrized C (all) or the measured columns, NaN elsewhere (paper); "paper":
// the paper's constants of the measured columns.
void put_stiffness(py::dict& d, LoadCases cases, const Matrix6d& C, const Matrix6d& columns,
                   const std::vector<int>& measured) {
  d["C"] = matrix6_array(cases == LoadCases::all ? C : columns);
  d["measured"] = measured;
  const PaperConstants paper = paper_constants(columns);
  py::dict constants;
  constants["C11"] = paper.C11, constants["C12"] = paper.C12, constants["C44"] = paper.C44;
  d["paper"] = constants;
}

py::dict dynamic_dict(const DynamicResult& r, LoadCases cases) {
  py::dict d;
  put_stiffness(d, cases, r.C, r.columns, r.measured);
  d["reference_stress"] = vector6_array(r.reference_stress);
  d["time_step"] = r.time_step, d["friction"] = r.friction;
  d["bond_stiffness"] = r.bond_stiffness, d["dmin_over_d"] = r.dmin_over_d;
  d["asymmetry"] = r.asymmetry, d["total_steps"] = r.total_steps, d["wall_seconds"] = r.wall_seconds;
  py::list runs;
  for (const DynamicRun& run : r.runs) {
    py::dict one;
    one["voigt"] = run.voigt, one["strain"] = run.strain, one["steps"] = run.steps;
    one["time"] = run.time, one["wall_seconds"] = run.wall_seconds;
    one["relative_change"] = run.relative_change, one["stress"] = vector6_array(run.stress);
    runs.append(one);
  }
  d["runs"] = runs;
  return d;
}

py::dict nonlinear_dict(const NonlinearResult& r, LoadCases cases) {
  py::dict d;
  put_stiffness(d, cases, r.C, r.columns, r.measured);
  d["formulation"] = r.formulation;
  d["error_estimate"] = r.error_estimate, d["solver_error"] = r.solver_error;
  d["truncation_error"] = r.truncation_error, d["asymmetry"] = r.asymmetry;
  d["wall_seconds"] = r.wall_seconds;
  py::list solves;
  for (const NonlinearSolve& s : r.solves) {
    py::dict one;
    one["voigt"] = s.voigt, one["strain"] = s.strain, one["iterations"] = s.iterations;
    one["termination"] = s.termination, one["initial_force"] = s.initial_force;
    one["relative_force"] = s.relative_force, one["seconds"] = s.seconds;
    one["stress"] = vector6_array(s.stress);
    solves.append(one);
  }
  d["solves"] = solves;
  return d;
}


void bind_dynamic(py::module_& m) {
  m.def(
      "dynamic_stiffness",
      [](const Network& network, double strain, const std::string& load_cases, bool central_differences,
         double tolerance, long window, long max_steps, double mass, double bond_stiffness,
         double dmin_over_d, double friction_factor, double time_step_factor, double time_step,
         double friction) {
        DynamicOptions o;
        o.strain = strain, o.load_cases = load_cases_from(load_cases);
        o.central_differences = central_differences, o.tolerance = tolerance, o.window = window;
        o.max_steps = max_steps, o.mass = mass, o.bond_stiffness = bond_stiffness;
        o.dmin_over_d = dmin_over_d, o.friction_factor = friction_factor;
        o.time_step_factor = time_step_factor, o.time_step = time_step, o.friction = friction;
        std::string why;
        if (!o.is_valid(&why)) throw InvalidInput(why);
        const DynamicResult r = interruptible([&](const InterruptCheck& check) {
          o.interrupt = check;
          return dynamic_stiffness(network, o);
        });
        return dynamic_dict(r, o.load_cases);
      },
      py::arg("network"), py::arg("strain") = 1e-4, py::arg("load_cases") = "paper",
      py::arg("central_differences") = false, py::arg("tolerance") = 1e-8, py::arg("window") = 1000,
      py::arg("max_steps") = 200000, py::arg("mass") = 1.0, py::arg("bond_stiffness") = 0.0,
      py::arg("dmin_over_d") = 0.0, py::arg("friction_factor") = 1.0,
      py::arg("time_step_factor") = 0.02, py::arg("time_step") = 0.0, py::arg("friction") = 0.0,
      R"doc(
C by the paper's damped dynamic relaxation (leapfrog with viscous friction), as
`qrl-stiffness --method dynamic`: each load case strains the box by `strain` and integrates until
the stress stops changing; column J = (sigma(eps) - sigma(0))/eps, so it differs from the exact C
by O(eps) (central_differences: O(eps^2), twice the cost). Releases the GIL; Ctrl-C stops it.

strain               eps, 0 < eps <= 0.1; default 1e-4
load_cases           'paper' (default; e_1 and e_6: columns 1 and 6) or 'all' (the full 6x6)
central_differences  two runs at +-eps; default False
tolerance            converged when every relevant stress component varied by less than this
                     (relative) over the last `window` steps; default 1e-8
window               steps; default 1000
max_steps            per run; reaching it raises qrl.SolverFailure; default 200000
mass                 particle mass m; default 1
bond_stiffness       c_L of the time-step and friction scales (0: the median bond stiffness)
dmin_over_d          d_min/d of the time step (0: c_L / the largest bond stiffness)
friction_factor      friction = friction_factor*sqrt(c_L*m); default 1
time_step_factor     dt = time_step_factor*pi*sqrt(d_min/d)*sqrt(m/c_L); default 0.02
time_step, friction  explicit values (0: the formulas above)

Returns a dict: C (6x6; NaN outside the measured columns with 'paper'), measured (Voigt indices),
paper (C11, C12, C44 of the measured columns), time_step, friction, asymmetry, total_steps,
wall_seconds, runs (one dict per relaxation: voigt, strain, steps, time, relative_change, stress).
)doc");

}

void bind_nonlinear(py::module_& m) {
  m.def(
      "nonlinear_stiffness",
      [](const Network& network, double strain, const std::string& load_cases,
         const std::string& formulation, double gradient_tolerance, double accept_tolerance,
         double error_tolerance, int max_iterations, int lbfgs_rank) {
        NonlinearOptions o;
        o.strain = strain, o.load_cases = load_cases_from(load_cases);
        o.formulation = choice_from<NonlinearFormulation>(
            formulation, "formulation",
            {{"automatic", NonlinearFormulation::automatic},
             {"gradient_lbfgs", NonlinearFormulation::gradient_lbfgs},
             {"least_squares", NonlinearFormulation::least_squares}});
        o.gradient_tolerance = gradient_tolerance, o.accept_tolerance = accept_tolerance;
        o.error_tolerance = error_tolerance, o.max_iterations = max_iterations, o.lbfgs_rank = lbfgs_rank;
        std::string why;
        if (!o.is_valid(&why)) throw InvalidInput(why);
        const NonlinearResult r = interruptible([&](const InterruptCheck& check) {
          o.interrupt = check;
          return nonlinear_stiffness(network, o);
        });
        return nonlinear_dict(r, o.load_cases);
      },
      py::arg("network"), py::arg("strain") = 1e-4, py::arg("load_cases") = "paper",
      py::arg("formulation") = "automatic", py::arg("gradient_tolerance") = 1e-10,
      py::arg("accept_tolerance") = 1e-5, py::arg("error_tolerance") = 1e-5,
      py::arg("max_iterations") = 200000, py::arg("lbfgs_rank") = 20, R"doc(
C by minimising the full nonlinear energy with Ceres at +-strain and +-2 strain (central
differences of the energy-conjugate stress, Richardson-extrapolated), as `qrl-stiffness --method
nonlinear`: agrees with static_stiffness to O(strain^4) plus the minimiser's tolerance. Releases the GIL; Ctrl-C stops it.

strain              eps, 0 < eps <= 0.1; default 1e-4
load_cases          'paper' (default; columns 1 and 6) or 'all'
formulation         'automatic' (default: least squares when every stiffness >= 0, else LBFGS),
                    'least_squares' (Levenberg-Marquardt) or 'gradient_lbfgs'
gradient_tolerance  stop at this residual force relative to the initial one; default 1e-10
accept_tolerance    a minimisation ending above this relative force raises qrl.SolverFailure; 1e-5
error_tolerance     a result whose solver error estimate exceeds this raises qrl.SolverFailure; 1e-5
max_iterations      per minimisation; default 200000
lbfgs_rank          LBFGS memory; default 20

Returns a dict: C (6x6; NaN outside the measured columns with 'paper'), measured, paper,
formulation, error_estimate, solver_error, truncation_error (relative to max|C|; estimates:
solver_error a scale of the residual forces' effect, truncation_error the correction the
extrapolation applied, the O(strain^2) truncation of the plain central difference), asymmetry,
wall_seconds, solves (voigt, strain, iterations, termination, relative_force, seconds, stress).
)doc");
}

}  // namespace

void bind_cross_checks(py::module_& m) {
  bind_dynamic(m);
  bind_nonlinear(m);
}

}  // namespace qrl::python
