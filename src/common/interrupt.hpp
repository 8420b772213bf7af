#pragma once
// The polling side of qrl::InterruptCheck (qrl/error.hpp), shared by the solvers.
#include <string>

#include "qrl/error.hpp"

namespace qrl::internal {

// Throws qrl::Interrupted ("<what>: interrupted") when the check is set and asks to stop.
inline void throw_if_interrupted(const InterruptCheck& check, const char* what) {
  if (check && check()) throw Interrupted(std::string(what) + ": interrupted");
}

}  // namespace qrl::internal
