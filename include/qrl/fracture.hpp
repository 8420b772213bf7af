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
//     definiteness (negative angle springs), or after max_breaks breaks; with
//     stop_rule = peak also once the peak of the stress along m is behind (FractureStopRule).
// Modulus along m: 1/(σ̂ᵀC⁻¹σ̂) under uniaxial stress (σ̂ = m⊗m in Voigt), ĝᵀCĝ under uniaxial
// strain (ĝ the Voigt strain of m⊗m, engineering shear).
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"
#include "qrl/names.hpp"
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
// When a run ends (besides max_breaks, no bond in tension and lost definiteness):
//   failure  the modulus along m below stop_fraction of the initial one ("modulus");
//   peak     also once the peak of the stress along m is passed ("past peak"): at the first
//            event where BOTH (a) the modulus along m is below peak_modulus_fraction (0.5) of
//            the modulus at the peak event (the one of the largest stress so far), and (b) the
//            last peak_window (100) events' stresses along m are all below peak_stress_fraction
//            (0.95) of that peak.
// Why the peak is then behind: the stress at an event is the modulus along m times the strain
// along m at the break, σ = M·ε. M never rises from one event to the next (removing a spring of
// k > 0 lowers C in the Loewner order, so ĝᵀCĝ falls and σ̂ᵀC⁻¹σ̂ rises; pruned rattlers carry
// nothing), so every later event has σ ≤ M_now·ε < peak_modulus_fraction·M_peak·ε, and beats
// the peak σ_peak = M_peak·ε_peak only with a break strain ε > ε_peak/peak_modulus_fraction:
// twice the peak's at 0.5. In a quasi-random lattice the break strain stays near the peak's until
// the specimen is nearly cut (data/fracture/N10_x_events.csv, N = 10 to failure: 0.57–1.02 of
// the peak's over events 0..4000 while M falls to 0.22 of the initial). Perfect FCC is the
// hard case: once the most stretched bond family is broken the next one takes the load at a
// larger strain, and the true peak can come after the stress has sagged for hundreds of events
// (N = 5 along <100>: 1.21× the first peak, at 1.74× its strain and 0.70× its modulus) — the
// fraction 0.9 first tried stopped 9 of the 40 perfect-FCC runs of data/strength/ before their
// peak, 0.69 is the largest that keeps every run there and in the tests, so 0.5 has a margin
// (it asks for a jump of the break strain to 2× where 1.45× was seen). (b) asks the envelope to
// have stayed clear of the peak for a while too. A heuristic, not a proof (ε is not bounded a
// priori, and negative angle springs can raise M): the README gives its check on the data. The
// events up to the stop are those of the run to failure, bit for bit, so when no later event
// beats the peak the strength, peak event and strain at peak are the same bits.
enum class FractureStopRule { failure, peak };
// Why a run ended (FractureResult::stop_reason):
//   modulus             the modulus along m fell below stop_fraction of the initial one;
//   no_bond_in_tension  nothing left to break: no intact bond stretches under the load;
//   lost_definiteness   the next removal would make the Hessian indefinite (negative angle
//                       springs): the model ends there, with stiffness left along m;
//   max_breaks          max_breaks events were run;
//   past_peak           the peak rule (stop_rule = peak) found the peak behind.
enum class FractureStop { modulus, no_bond_in_tension, lost_definiteness, max_breaks, past_peak };

// "stress", "strain"; "auto", "update", "refactorize"; "failure", "peak"; "modulus",
// "no bond in tension", "lost definiteness", "max breaks", "past peak" (as the JSON and CSV spell
// them). from_string returns false (and leaves *value alone) for any other text.
const char* to_string(FractureLoad value);
const char* to_string(FractureRoute value);
const char* to_string(FractureStopRule value);
const char* to_string(FractureStop value);
bool from_string(const std::string& text, FractureLoad* value);
bool from_string(const std::string& text, FractureRoute* value);
bool from_string(const std::string& text, FractureStopRule* value);
template <>
std::vector<std::string> names_of<FractureLoad>();
template <>
std::vector<std::string> names_of<FractureRoute>();
template <>
std::vector<std::string> names_of<FractureStopRule>();
bool from_string(const std::string& text, FractureStop* value);

struct FractureOptions {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // m, any nonzero length (normalised)
  FractureLoad load = FractureLoad::stress;
  double break_strain = 1e-3;   // ε_c, 0 < ε_c < 1 (dimensionless)
  double stop_fraction = 1e-3;  // stop when modulus_m < stop_fraction·initial; 0 < f < 1
  long max_breaks = 1000000;    // ≥ 1
  FractureRoute route = FractureRoute::automatic;
  FractureStopRule stop_rule = FractureStopRule::failure;
  // The peak rule's parameters (FractureStopRule; used only with stop_rule = peak):
  double peak_modulus_fraction = 0.5;  // (a): modulus_m < this·modulus at the peak; 0 < f < 1
  double peak_stress_fraction = 0.95;  // (b): stress_m < this·peak stress; 0 < f < 1
  long peak_window = 100;              // (b): over the last this many events; ≥ 1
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
  FractureRoute route = FractureRoute::update;  // as run: update or refactorize (never automatic)
  FractureStop stop_reason = FractureStop::max_breaks;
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

// One line: the strength, where the run ended and why, the rattlers, the certificate's largest
// load error and residual, the route and its refreshes, the wall time, e.g. "strength 0.00501475 at
// strain 0.000802033 after 6 breaks; failed after 442 breaks (modulus), 0 rattlers; largest load
// error 1.1e-13, residual 2.7e-15; route update, 0 refreshes; 0.069 s".
std::string brief_report(const FractureResult& result);

// Whether a run that stopped for `stop_reason` ended because the specimen failed: modulus (no
// stiffness left along m) and no_bond_in_tension (nothing left to break: the load is carried
// by nothing that stretches). Not max_breaks and past_peak (stopped on purpose, the specimen
// still stands), nor lost_definiteness: the model stops there because a removal would make the
// network's Hessian indefinite (negative angle springs), with stiffness left along m, so the
// specimen has not been shown to fail; its events are still those of the model up to that point.
bool fracture_failed(FractureStop stop_reason);

}  // namespace qrl
