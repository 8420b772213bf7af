#pragma once
// The strength isotropy study (qrl-strength): one lattice broken (qrl/fracture.hpp; to failure,
// or with FractureStopRule::peak until the peak is behind) along many directions, over realizations, and the spread of the strength over directions.
//
// Directions: the 3 cube axes <100>, the 6 face diagonals <110>, the 4 body diagonals <111>
// (m and −m are the same uniaxial load), then `random_directions` uniform on the sphere
// (z = 1 − 2u, φ = 2πv from the 53-bit uniform doubles of a std::mt19937_64 seeded with
// `direction_seed`: the same directions on every machine).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/fracture.hpp"
#include "qrl/lattice.hpp"

namespace qrl::internal {

struct StrengthDirection {
  std::string label;  // "100", "110", "1-10", ..., "random 3"
  Eigen::Vector3d m = Eigen::Vector3d::UnitX();  // normalised
};

// The 13 symmetry directions, then `random` ones.
std::vector<StrengthDirection> strength_directions(int random, std::uint64_t seed);

struct StrengthOptions {
  QrlParameters lattice;
  int realizations = 5;                 // ≥ 1
  int random_directions = 7;            // ≥ 0
  std::uint64_t direction_seed = 1;
  FractureOptions fracture;             // direction ignored: set per run (stop_rule: the caller's)
  int threads = 0;                      // workers over (realization, direction) pairs; 0: all cores
  std::function<void(const std::string&)> progress;  // serialized; may be empty
};

struct StrengthRun {
  int direction = 0, realization = 0;
  double strength = 0, strain_at_peak = 0, initial_modulus = 0;
  long breaks_to_peak = 0;
  long breaks = 0;              // the events run
  bool failed = false;          // the run ended because the specimen failed (qrl::fracture_failed)
  long breaks_to_failure = -1;  // = breaks when failed, else -1 (not known: the run stopped before)
  int rattlers = 0;
  FractureStop stop_reason = FractureStop::max_breaks;
  double seconds = 0;
};

struct StrengthStudy {
  StrengthOptions options;
  std::vector<StrengthDirection> directions;
  std::vector<StrengthRun> runs;         // by (direction, realization), direction-major
  std::vector<Statistic> by_direction;   // strength over realizations, per direction
  std::vector<Statistic> modulus_by_direction;
  // The spread over directions of the per-direction mean strength: max/min and the coefficient
  // of variation (std/mean), and the same within each realization, averaged over realizations
  // (with its standard error): the anisotropy of one specimen, free of the realization scatter
  // that the means over only a few realizations still carry.
  double max_over_min = 0, cv = 0;
  Statistic realization_max_over_min, realization_cv;
  double wall_seconds = 0;
};

// Throws as quasi_static_fracture does; an error in any run stops the study.
StrengthStudy run_strength_study(const StrengthOptions& options);

}  // namespace qrl::internal
