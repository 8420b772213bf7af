#pragma once
// The evidence of a static C (conventions §4), shared by the serial static path
// (static_stiffness.cpp) and the one across MPI ranks (petsc_module/): the thresholds, the probe
// right-hand side, the solver's error estimate against the promise, and C in the network's units
// with the refusals of what double precision cannot give. One place, so both paths promise and
// refuse alike.
#include <Eigen/Core>
#include <cstdint>

#include "mechanics/linear_response.hpp"
#include "mechanics/spring_system.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::internal {

// Below this relative size of the non-affine forces the lattice needs no relaxation: on a lattice
// whose every site is an inversion centre Ξ is exactly zero and only round-off (~1e-16 of the
// scale) remains; the relaxation term is then O(ρ²) of the Born term, far below double precision.
constexpr double kNoRelaxation = 1e-10;

// A fixed pseudo-random sequence (xorshift64; the same on every run, thread and rank count), values
// in [−½, ½): the probe right-hand side whose Lanczos values estimate λ_min(M⁻¹H) in the residual
// bound (from above: a Ritz value lies inside the spectrum).
class ProbeSequence {
 public:
  double next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    return static_cast<double>(state_ >> 11) * 0x1.0p-53 - 0.5;
  }

 private:
  std::uint64_t state_ = 0x9E3779B97F4A7C15ull;
};

// The probe's relative residual by which its smallest Ritz value estimates λ_min(M⁻¹H), whatever
// the strain columns' tolerance: after only a few steps (a loose --cg-tol) the smallest Ritz value
// is far above λ_min and the residual bound falls below the error (measured, --cg-tol 0.5, N = 6:
// an estimate of 1.3e-3 for an actual 2.05e-3 with the probe stopped at 0.5).
constexpr double kProbeTolerance = 1e-4;

// The relaxed stiffness (natural units) with the solver's estimate of its error.
struct RelaxationEvidence {
  RelaxationEvidence(Eigen::Index columns, double promise)
      : solver_error(Eigen::VectorXd::Zero(columns)), promise(promise), promise_met(promise) {}

  RelaxedStiffness relaxed;
  Eigen::VectorXd solver_error;  // estimated ‖e_c‖²_H per column
  double promise;                // promised_relative_error of the options
  double promise_met;            // the promise, raised to what double precision allows

  // The solver's estimated relative error of C (∞ before anything is solved).
  double relative_error() const;
  // The promise, or ten times the round-off of C itself where a tolerance asks for more than
  // double precision can give.
  double achievable() const;
};

// The springs' stiffness contrast (largest/median |k|, natural units) as the error estimate takes
// it: the network's own, or an upper bound of it (across ranks, where no rank has every spring).
struct StiffnessContrast {
  double value = 0;
  bool upper_bound = false;
};

// Throws qrl::SolverFailure (H too ill-conditioned for double precision, naming the contrast)
// where rounding H's assembly alone, (4ε·contrast)² of C, exceeds `promise`. A Hessian positive
// semi-definite by construction that a solver finds not positive definite is floppy only when
// this passes: beyond it the breakdown is double precision's, not the lattice's.
void require_conditioning_within(const StiffnessContrast& contrast, double promise);

// C in the network's units from the evidence, with its diagnostics: the error estimate (solver,
// assembly under `contrast` when relaxed, round-off), the paper's constants, the symmetrised C and
// its positive definiteness. `unit` is the system's natural_units, `volume` its box volume in them.
// Throws qrl::SolverFailure where contrast or round-off leave less than the promise,
// qrl::InvalidInput where C overflows in the network's units, qrl::UnstableLattice where C is not
// positive definite. Adds its time to result.timings.born.
void stiffness_with_diagnostics(const StiffnessContrast& contrast, const UnitScale& unit, double volume,
                                Components components, const RelaxationEvidence& evidence,
                                StiffnessResult& result);

}  // namespace qrl::internal
