#pragma once
// Thrown by the fuzz checks (tests/fuzz/*_check.hpp) when a rule is broken: the fuzzers abort on
// it, the corpus replay tests fail with its message.
#include <stdexcept>

namespace qrl_fuzz {

struct Violation : std::logic_error {
  using std::logic_error::logic_error;
};

}  // namespace qrl_fuzz
