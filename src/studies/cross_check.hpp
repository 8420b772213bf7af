#pragma once
// The cross-checks of qrl/cross_checks.hpp (dynamic relaxation, nonlinear minimisation) run as an
// ensemble, one realization after the other, and reported in the shape of a static ensemble
// result, so that qrl-stiffness --method dynamic|nonlinear prints the same table and writes the
// same JSON keys as the static method.
//
// In each RealizationResult: diagnostics.solver = "dynamic" or the nonlinear formulation;
// iterations = time steps (dynamic, capped at INT_MAX) or minimiser iterations (nonlinear);
// residual = the largest final relative stress change over a window (dynamic) or relative
// residual force (nonlinear); rcond = NaN; timings.solve = timings.total = the method's wall
// time (s). With all six load cases C is the full (symmetrized) C; with the paper's two only the
// measured columns ε_11 and ε_12 are set, as measured (the rest NaN, null in the JSON), and so are
// NaN the smallest eigenvalue of C and max|C − Cᵀ|, and the moduli that need the full C; C11, C12,
// C44 are the paper's (qrl::paper_constants). Moduli in the units of C: c_L/d.
#include <functional>
#include <string>
#include <vector>

#include "qrl/cross_checks.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network.hpp"

namespace qrl::internal {

// What to run (in) and what it resolved and recorded (out), shared by every realization.
struct CrossCheck {
  std::string method;              // in: "dynamic" or "nonlinear"
  DynamicOptions dynamic;          // in: method "dynamic"
  NonlinearOptions nonlinear;      // in: method "nonlinear"
  // out, dynamic with dynamic.record_history: every realization's checkpoints, in order, and the
  // realization index of each.
  std::vector<DynamicCheckpoint> history;
  std::vector<int> history_realization;
  std::string description;         // out: the method in words (the JSON "method")
  double time_step = 0, friction = 0;  // out, dynamic: as resolved (the same for every realization)
};

// One network as realization `index`. Throws what dynamic_stiffness / nonlinear_stiffness throw.
RealizationResult cross_check_one(const Network& network, int index, CrossCheck& check);

// A network from a file as the one realization 0, summarized (the scales c_L and d_min/d are
// then the network's own: qrl/cross_checks.hpp); wall_seconds in s.
EnsembleResult cross_check_network(const Network& network, CrossCheck& check);

// Realizations 0 .. realizations−1 of the generated lattice (validated by the caller), one after
// the other, summarized; the dynamic method at the lattice's scales, c_L and d_min/d = 1 − k_dev
// (set in check.dynamic). A failure is rethrown with "realization r: " before its message.
// progress (may be empty) gets "realization r done (r+1/realizations)" after each.
EnsembleResult cross_check_ensemble(const QrlParameters& lattice, int realizations, CrossCheck& check,
                                    const std::function<void(const std::string&)>& progress);

}  // namespace qrl::internal
