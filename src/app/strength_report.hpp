#pragma once
// What qrl-strength writes: the runs as CSV, the summary as JSON, strength against direction as
// a PNG, and the table it prints.
#include <nlohmann/json.hpp>

#include <ostream>
#include <string>

#include "studies/strength_study.hpp"

namespace qrl::internal {

// direction,label,mx,my,mz,realization,strength,strain_at_peak,breaks_to_peak,breaks_to_failure,
// initial_modulus,rattlers,stop_reason,seconds (round-trip precision).
void write_strength_csv(std::ostream& out, const StrengthStudy& study);
nlohmann::json strength_json(const StrengthStudy& study);
void print_strength_table(std::ostream& out, const StrengthStudy& study);
void plot_strength_png(const std::string& path, const StrengthStudy& study, const std::string& title);

}  // namespace qrl::internal
