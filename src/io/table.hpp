#pragma once
// The human-readable result table.
#include <iosfwd>

#include "qrl/ensemble.hpp"

namespace qrl::internal {

void print_ensemble(std::ostream& out, const EnsembleResult& result);

}  // namespace qrl::internal
