#include "studies/cross_check.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <climits>
#include <limits>

#include "common/text.hpp"
#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// C as reported: all six load cases give the full (symmetrized) C; the paper's two give only the
// measured columns, as measured (the rest NaN), and C11, C12, C44 by the paper's definition.
void set_measured(StiffnessResult& s, LoadCases cases, const Matrix6d& C,
                  const Matrix6d& columns) {
  s.complete = cases == LoadCases::all;
  s.C = s.complete ? C : columns;
  s.paper = paper_constants(s.C);
}

}  // namespace

RealizationResult cross_check_one(const Network& network, int index, CrossCheck& check) {
  RealizationResult r;
  r.index = index;
  r.particles = network.particle_count();
  r.bonds = static_cast<long>(network.bonds().size());
  r.angles = static_cast<long>(network.angles().size());
  auto& d = r.stiffness.diagnostics;
  d.rcond = std::numeric_limits<double>::quiet_NaN();
  double wall = 0;
  if (check.method == "dynamic") {
    const DynamicResult dyn = dynamic_stiffness(network, check.dynamic);
    set_measured(r.stiffness, check.dynamic.load_cases, dyn.C, dyn.columns);
    d.solver = "dynamic";
    d.iterations = static_cast<int>(std::min<long>(dyn.total_steps, INT_MAX));
    for (const auto& run : dyn.runs) d.residual = std::max(d.residual, run.relative_change);
    d.asymmetry = dyn.asymmetry;
    // Dynamic relaxation has no estimate of its error (its stopping rule, the stress's change
    // over a window, says nothing about the distance to the relaxed state): NaN, null in JSON.
    d.error_estimate = d.solver_error = d.rounding_error = std::numeric_limits<double>::quiet_NaN();
    for (const auto& c : dyn.history) {
      check.history.push_back(c);
      check.history_realization.push_back(index);
    }
    check.description = "dynamic: leapfrog with viscous friction (Tsaplin & Kuzkin 2018)";
    check.time_step = dyn.time_step;
    check.friction = dyn.friction;
    wall = dyn.wall_seconds;
  } else {
    const NonlinearResult non = nonlinear_stiffness(network, check.nonlinear);
    set_measured(r.stiffness, check.nonlinear.load_cases, non.C, non.columns);
    d.solver = non.formulation;
    for (const auto& s : non.solves) {
      d.iterations += s.iterations;
      d.residual = std::max(d.residual, s.relative_force);
    }
    d.asymmetry = non.asymmetry;
    d.error_estimate = non.error_estimate;
    d.solver_error = non.solver_error;
    check.description = "nonlinear: " + non.formulation + ", central differences at eps and 2 eps, extrapolated";
    wall = non.wall_seconds;
  }
  if (r.stiffness.complete)
    d.min_eigenvalue_C = Eigen::SelfAdjointEigenSolver<Matrix6d>(r.stiffness.C).eigenvalues()(0);
  else
    d.min_eigenvalue_C = d.asymmetry = std::numeric_limits<double>::quiet_NaN();
  r.stiffness.timings.solve = wall;
  r.stiffness.timings.total = wall;
  r.moduli = analyze(r.stiffness);
  return r;
}

EnsembleResult cross_check_network(const Network& network, CrossCheck& check) {
  EnsembleResult result;
  const auto t = Clock::now();
  result.realizations.push_back(cross_check_one(network, 0, check));
  summarize(result);
  result.wall_seconds = seconds_since(t);
  return result;
}

EnsembleResult cross_check_ensemble(const QrlParameters& lattice, int realizations, CrossCheck& check,
                                    const std::function<void(const std::string&)>& progress) {
  check.dynamic.bond_stiffness = lattice.c_L;
  check.dynamic.dmin_over_d = 1.0 - lattice.kdev;
  EnsembleResult result;
  const auto t0 = Clock::now();
  for (int r = 0; r < realizations; ++r) {
    auto t = Clock::now();
    const auto sites = quasi_random_sites(lattice, r);
    const double generate = seconds_since(t);
    t = Clock::now();
    const Network network = connect_springs(lattice_box(lattice), sites, spring_rules(lattice));
    const double springs = seconds_since(t);
    try {
      result.realizations.push_back(cross_check_one(network, r, check));
    } catch (const SolverFailure& e) {
      throw SolverFailure("realization " + std::to_string(r) + ": " + e.what());
    } catch (const UnstableLattice& e) {
      throw UnstableLattice("realization " + std::to_string(r) + ": " + e.what());
    }
    result.realizations.back().generate_seconds = generate;
    result.realizations.back().springs_seconds = springs;
    if (progress)
      progress("realization " + std::to_string(r) + " done (" + std::to_string(r + 1) + "/" +
               std::to_string(realizations) + ")");
  }
  summarize(result);
  result.wall_seconds = seconds_since(t0);
  return result;
}

}  // namespace qrl::internal
