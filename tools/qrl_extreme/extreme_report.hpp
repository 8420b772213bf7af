#pragma once
// The Markdown report of the extreme-case study (studies/extreme_cases.hpp), as qrl-extreme
// writes it to docs/extreme_cases.md: a header explaining the columns and the checks' bounds, one
// table row per case, a summary with notes, and the table of stability thresholds.
#include <string>

#include "studies/extreme_cases.hpp"

namespace qrl::internal {

// One case as a table row (also the tool's progress line): group, case, outcome, C11 (c_L/d),
// ν, η, residual, rcond, κ(H), the checks, the message; "–" for what is not available.
std::string extreme_row_text(const ExtremeOutcome& outcome);

// The whole report. command: the command line that made it, quoted in the report's first line.
std::string extreme_cases_markdown(const ExtremeStudy& study, const std::string& command);

}  // namespace qrl::internal
