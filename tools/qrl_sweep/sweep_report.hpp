#pragma once
// qrl-sweep's human-readable report: the table of the points and the crossings of a level, as
// text for a terminal (the CSV tables are studies/sweep_csv.hpp's).
#include <iosfwd>
#include <string>

#include "qrl/sweep.hpp"

namespace qrl::internal {

// One line per point: the swept value, its status, eta and nu (mean +- standard error), E (all
// in c_L/d), bonds and angle springs per particle, and the solver and stability check used; an
// unstable or failed point shows its spring counts and why instead of the moduli.
void print_sweep_summary(std::ostream& out, const SweepResult& result);

// Where the mean of `quantity` (a name of sweep_quantities()) crosses `level` (in its units),
// with the propagated error and, when the points hold realizations, the spread of the single
// realizations' crossings (find_crossings); or one line saying it is not crossed, with the range
// of the means over the stable points. Throws qrl::InvalidInput for an unknown quantity.
void print_sweep_crossings(std::ostream& out, const SweepResult& result, const std::string& quantity,
                           double level);

}  // namespace qrl::internal
