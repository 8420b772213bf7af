#pragma once
// A sweep as CSV tables, and the summary table read back (qrl-sweep --replot). Table I/O of the
// io layer, over the studies' SweepResult; numbers as common/text.hpp's shortest_text
// (values, parameters) or %.10g (moduli; "nan" for a non-finite one).
#include <iosfwd>
#include <string>
#include <vector>

#include "qrl/sweep.hpp"

namespace qrl::internal {

// One row per point, in the sweep's order. Columns (header line first, no comment lines):
//   parameter,value,cells,kdev,acut,cL,d,cphi0,lmin,seed,realizations,components,solver_option,
//   status,solver,stability,C11_mean,C11_sem,C12_mean,C12_sem,C44_mean,C44_sem,eta_mean,eta_sem,
//   nu_mean,nu_sem,E_mean,E_sem,A_U_mean,A_U_sem,bonds_per_particle,angles_per_particle,
//   counted_realizations,wall_s,message
// parameter: the swept one's name; value: its value (also in its own column); components: all or
// cubic (with cubic, C11 = C_11, C12 = (C_21 + C_31)/2 and C44 = C_66 of the two solved strain
// columns, otherwise the cubic averages of the full C); solver_option: auto, cholmod or cg as
// asked; solver and stability: as used (StiffnessDiagnostics; '+' joins differing ones); status:
// stable, unstable or failed, and then the moduli fields are empty and message says why
// (quoted CSV). Moduli in c_L/d (times the units of --cL/--d); *_sem = standard error of the mean
// over the realizations.
extern const std::vector<std::string> kSweepCsvColumns;
void write_sweep_csv(std::ostream& out, const SweepResult& result);

// Long format, one row per realization of every stable point:
//   parameter,value,realization,particles,bonds,angles,C11,C12,C44,eta,nu,E,A_U,solver,stability
void write_sweep_realizations_csv(std::ostream& out, const SweepResult& result);

// Reads write_sweep_csv's output back (the per-realization data are not in it); solver,
// stability and message come back escaped (common/text.hpp: the bytes outside printable ASCII
// as \xNN), as every text of the file a message quotes. Throws qrl::InvalidInput naming the line
// for anything else.
SweepResult read_sweep_csv(std::istream& in);

}  // namespace qrl::internal
