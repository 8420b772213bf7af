#pragma once
// What qrl-strength writes: the runs as CSV, the summary as JSON, strength against direction as
// a PNG, and the table it prints.
#include <nlohmann/json.hpp>

#include <ostream>
#include <string>

#include "studies/strength_study.hpp"

namespace qrl::internal {

// direction,label,mx,my,mz,realization,strength,strain_at_peak,breaks_to_peak,breaks_to_failure,
// initial_modulus,rattlers,stop_reason,breaks,failed,seconds (round-trip precision);
// breaks_to_failure is empty when the run did not fail (failed = false: it stopped at
// "max breaks" or "past peak", or on "lost definiteness"), breaks the events run.
void write_strength_csv(std::ostream& out, const StrengthStudy& study);
nlohmann::json strength_json(const StrengthStudy& study);
void print_strength_table(std::ostream& out, const StrengthStudy& study);
void plot_strength_png(const std::string& path, const StrengthStudy& study, const std::string& title);

}  // namespace qrl::internal
