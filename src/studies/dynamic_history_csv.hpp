#pragma once
// The checkpoints of qrl-stiffness --method dynamic --history, as CSV: one row per checkpoint of
// every realization, in order, under the header
//   realization,voigt,strain,step,time,wall_s,s11,s22,s33,s23,s13,s12,C1J,C2J,C3J,C4J,C5J,C6J,
//   relative_change
// voigt: the load case J, 1..6; strain: the signed strain applied; step and time (simulated, in
// the network's time unit); wall_s: s since that realization's dynamic_stiffness started; s11 ..
// s12: the Cauchy stress (Voigt order, units of C times strain); C1J .. C6J: the estimate of
// column J of C from it (c_L/d); relative_change: over the last window (nan before the first).
// Numbers with round-trip precision (%.17g) except wall_s and relative_change.
#include <iosfwd>

#include "studies/cross_check.hpp"

namespace qrl::internal {

// check.history and check.history_realization as cross_check_ensemble / cross_check_network
// recorded them (dynamic.record_history).
void write_dynamic_history_csv(std::ostream& out, const CrossCheck& check);

}  // namespace qrl::internal
