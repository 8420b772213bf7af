#pragma once
// Many realizations of a quasi-random lattice, each generated, connected and solved statically,
// in parallel; results are placed by realization index, so they do not depend on the thread count.
#include <functional>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace qrl {

struct EnsembleOptions {
  QrlParameters lattice;
  int realizations = 10;  // ≥ 1
  StaticOptions solver;
  // Threads in all, 0 = all hardware threads: min(realizations, threads) workers over
  // realizations, the rest shared among them for the solver's OpenMP loops. With threads = T the
  // run uses at most T cores (BLAS is kept on one thread, see linalg/cholmod_factor.cpp).
  int threads = 0;
  // Called (serialized) with a one-line message as each realization finishes; may be empty.
  std::function<void(const std::string&)> progress;

  // Checked by run_ensemble before any work: false, with the option, its value and the allowed
  // range in *why (when given), for an invalid lattice, realizations < 1, threads < 0 or invalid
  // solver options.
  bool is_valid(std::string* why = nullptr) const;
};

struct RealizationResult {
  int index = 0;
  int particles = 0;
  long bonds = 0, angles = 0;
  double generate_seconds = 0, springs_seconds = 0;
  StiffnessResult stiffness;
  Moduli moduli;
};

struct EnsembleResult {
  std::vector<RealizationResult> realizations;  // by index
  Matrix6d stiffness_mean = Matrix6d::Zero();
  // Statistics over realizations of each named value (same order as named_values()).
  std::vector<std::string> names;
  std::vector<Statistic> statistics;
  double wall_seconds = 0;
};

// Throws as static_stiffness does; an error in any realization stops the run and is rethrown with
// the realization's index in its message.
EnsembleResult run_ensemble(const EnsembleOptions& options);

// One network (e.g. read from a file) as a one-realization ensemble.
EnsembleResult run_single(const Network& network, const StaticOptions& options);

// Lets the solver's OpenMP loops on the calling thread use at most `threads` threads (≥ 1; the
// default is all cores, or OMP_NUM_THREADS). For work outside run_ensemble, which sets it in each
// of its workers. Results do not depend on it.
void limit_solver_threads(int threads);

// Fills stiffness_mean, names and statistics from realizations.
void summarize(EnsembleResult& result);

}  // namespace qrl
