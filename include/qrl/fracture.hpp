#pragma once
// Quasi-static brittle fracture of a spring network by sequentially linear analysis: the network
// is loaded monotonically along a direction m, the bond that first reaches its critical
// elongation breaks, the damaged network is loaded again, and so on (Rots et al.'s sequentially
// linear analysis, here with the exact relaxed linear response of each damaged state).
//
// The model (every choice here is reported in qrl-fracture's outputs):
//   - a bond breaks when its elongation strain (r − r0)/r0 under the relaxed response reaches
//     break_strain ε_c; compression never breaks a bond; an angle spring is removed with either
//     of its arm bonds (vertex–arm1, vertex–arm2);
//   - load: uniaxial stress σ = s·m⊗m (the other stresses zero) or uniaxial strain ε = e·m⊗m,
//     periodic box, small strain; the load factor (s or e) is a multiple of the unit load at
//     which every intact spring's elongation is linear, so the next bond to break is the one
//     reaching ε_c at the smallest load factor (ties within 1e-6 relative: the lowest index);
//   - rattlers: a break that leaves a mechanism (a particle or cluster no longer held by the
//     load-bearing network: H turns singular) is detected exactly (the determinant ratio
//     1 − k·gᵀH⁻¹g of the removal vanishes) and the mechanism's particles (the support of its
//     null vector H⁻¹g) are pruned with all their springs — springs that carry no load;
//   - stop: when the modulus along m falls below stop_fraction of its initial value, when no
//     intact bond is in tension, when a removal would make the load-bearing network lose
//     definiteness (negative angle springs), or after max_breaks breaks.
// Modulus along m: 1/(σ̂ᵀC⁻¹σ̂) under uniaxial stress (σ̂ = m⊗m in Voigt), ĝᵀCĝ under uniaxial
// strain (ĝ the Voigt strain of m⊗m, engineering shear).
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"
#include "qrl/network.hpp"

namespace qrl {

enum class FractureLoad { stress, strain };
// How each break is applied to the solution:
//   update       rank-one: the Sherman–Morrison update of the relaxed response and of C, and
//                CHOLMOD's rank-one downdate of the factor (one solve with one right-hand side
//                per removed spring);
//   refactorize  assemble and factorise H again after every removed spring, solve the six
//                columns: the reference, cost of a full static solve per event.
//   automatic    update (measured ≥ 50× cheaper per event from N = 4 up; see the README).
enum class FractureRoute { automatic, update, refactorize };

// "stress", "strain"; "auto", "update", "refactorize".
const char* to_string(FractureLoad value);
const char* to_string(FractureRoute value);
bool from_string(const std::string& text, FractureLoad* value);
bool from_string(const std::string& text, FractureRoute* value);

struct FractureOptions {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // m, any nonzero length (normalised)
  FractureLoad load = FractureLoad::stress;
  double break_strain = 1e-3;   // ε_c, 0 < ε_c < 1 (dimensionless)
  double stop_fraction = 1e-3;  // stop when modulus_m < stop_fraction·initial; 0 < f < 1
  long max_breaks = 1000000;    // ≥ 1
  FractureRoute route = FractureRoute::automatic;
  // The relaxed state is checked at every event: the relative force residual ‖Σ k·g·δ‖ over
  // (Σ k²·|g|²·|h|²)^½ (the size of Ξ without cancellation; g = ∂q/∂x, h = ∂q/∂ε)
  // must stay below this, else the response is recomputed from a new factorisation (and a
  // failure to get there is a qrl::SolverFailure).
  double residual_tolerance = 1e-8;
  // Every event is certified (src/stiffness/fracture.cpp, "The certificate"): the error estimate
  // of its load factor, relative, must stay below this, and no bond's estimate may reach across
  // the tie threshold (so that the bond chosen is the exact state's); otherwise the update route
  // refactorises, then refines the response (at most twice), and if that cannot decide either,
  // the run stops with qrl::SolverFailure naming the event. 0 < load_tolerance < 1e-2.
  double load_tolerance = 1e-8;
  InterruptCheck interrupt;  // polled at every event (qrl/error.hpp)
  std::function<void(const std::string&)> progress;  // a line every ~100 events; may be empty

  bool is_valid(std::string* why = nullptr) const;
};

struct FractureEvent {
  long event = 0;      // 0, 1, ...
  long bond = 0;       // index in the network's bond list
  int i = 0, j = 0;    // its particles
  double load = 0;     // load factor at the break: s (stress units) or e (strain)
  double strain_m = 0, stress_m = 0;  // m·ε·m and m·σ·m at the event, before the break
  double modulus = 0;  // modulus along m before the break (units of C)
  long springs_removed = 0;  // by this event: the bond, its angle springs and pruned springs
  int rattlers = 0;          // particles pruned so far (after this event)
  double residual = 0;       // relative force residual of the state the event was read from
  // The certificate of the event: the error estimate of `load`, relative (first order in the
  // state's true residual, doubled for the solve with the current factor, plus the round-off of
  // the bond's elongation), and the relative gap (runner-up load − load)/load to the lowest load
  // outside the tie set (+inf when no other bond is in tension).
  double load_error = 0, gap = 0;
};

struct FractureResult {
  std::vector<FractureEvent> events;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // m, normalised
  FractureLoad load = FractureLoad::stress;
  std::string route;        // "update" or "refactorize", as run
  std::string stop_reason;  // "modulus", "no bond in tension", "lost definiteness", "max breaks"
  Matrix6d initial_C = Matrix6d::Zero(), final_C = Matrix6d::Zero();
  double initial_modulus = 0, final_modulus = 0;
  double strength = 0;         // max stress_m over the events (0 without events)
  long peak_event = -1;        // the event of the strength
  double strain_at_peak = 0;
  std::vector<long> broken_bonds;  // in the order broken
  int rattlers = 0;                // particles pruned in all
  long refactorizations = 0;       // of the update route: the first, after rattlers, refreshes
  long refreshes = 0;    // fresh factorisations the certificate (or a doubtful d) asked for
  long refinements = 0;  // refinement steps U += H⁻¹R it asked for after a fresh one
  double max_load_error = 0;  // over the events, relative
  double min_gap = 0;         // over the events (+inf when every event had a single bond in tension)
  double max_residual = 0;         // over the events
  long factor_nonzeros = 0;        // of the first factorisation
  double setup_seconds = 0, event_seconds = 0, wall_seconds = 0;  // event_seconds: all events
};

// Throws qrl::InvalidInput (invalid network or options, a network not at rest),
// qrl::UnstableLattice (the intact network is not stable), qrl::SolverFailure (the relaxed state
// cannot be kept within residual_tolerance), qrl::Interrupted.
FractureResult quasi_static_fracture(const Network& network, const FractureOptions& options = {});

}  // namespace qrl
