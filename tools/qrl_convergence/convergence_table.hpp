#pragma once
// qrl-convergence's texts: the summary of a convergence study (studies/convergence_study.hpp),
// its CSV and the CSV read back for --from-csv.
#include <iosfwd>
#include <string>
#include <vector>

#include "studies/convergence_study.hpp"

namespace qrl::internal {

// "static CHOLMOD" or "static CG (<first preconditioner>) at tolerance <tol>".
std::string convergence_reference_text(const ConvergenceOptions& options);

// The plot's title and the CSV's first line: lattice, particles, reference.
std::string convergence_title(const ConvergenceStudy& study);

// The summary lines (each ending in '\n'): the reference, static to max_rel_err ≤ 1e-10 (wall
// and CPU), every dynamic series to ≤ 1e-6 with the key ratio, nonlinear.
std::string convergence_summary_text(const ConvergenceStudy& study, const ConvergenceSummary& summary);

// The CSV: '#' comment lines (the title first, then the lattice, the threads from
// OMP_NUM_THREADS and OPENBLAS_NUM_THREADS, the preconditioners as given on the command line
// (preconditioner_text), what the errors and times mean, and summary_text), then the header
//   method,setting,wall_time_s,rel_err_C11,rel_err_C12,rel_err_C44,max_rel_err,cpu_time_s,C11,
//   C12,C44,reference,detail
// and one line per row (texts quoted as RFC 4180 when they hold a comma, quote or newline;
// seconds to 1e-6, errors to 7 digits, constants to 15; reference: cholmod or cg).
void write_convergence_csv(std::ostream& out, const ConvergenceStudy& study,
                           const std::string& preconditioner_text, const std::string& summary_text);

// What --from-csv reads back from such a CSV: the title (after "# qrl-convergence: ") and the
// rows (a row is the reference when its setting says so), every text escaped (common/text.hpp:
// the bytes outside printable ASCII as \xNN). Throws qrl::InvalidInput, naming --from-csv, when
// the file cannot be read, a row has not 13 fields or a number field holds no number (naming its
// line, the text quoted escaped), or there is no row.
struct ConvergenceTable {
  std::string title;
  std::vector<ConvergenceRow> rows;
};
ConvergenceTable read_convergence_csv(const std::string& path);

}  // namespace qrl::internal
