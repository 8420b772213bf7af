#pragma once
// A network file read to be solved: every later refusal about one of its springs names the file
// line of that spring, like the reader's own refusals.
#include <string>

#include "qrl/network.hpp"

namespace qrl::internal {

// qrl::read_network_file, then the stress-free check the solvers make (every spring at rest);
// throws qrl::InvalidInput "<path>:<line>: bond 3 (0-1) is not at rest: ...".
Network read_network_to_solve(const std::string& path);

}  // namespace qrl::internal
