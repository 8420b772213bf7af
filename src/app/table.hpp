#pragma once
// The human-readable result table.
#include <iosfwd>

#include "qrl/ensemble.hpp"

namespace qrl::internal {

void print_ensemble(std::ostream& out, const EnsembleResult& result);

// What C11, C12, C44 mean in a result (its first realization decides): the cubic averages of the
// full C, or the paper's constants of the applied columns. Printed in the table and the JSON
// ("constants").
const char* constants_definition(const EnsembleResult& result);

}  // namespace qrl::internal
