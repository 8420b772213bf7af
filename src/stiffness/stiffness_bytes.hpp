#pragma once
// A StiffnessResult to bytes and back with every bit kept, for results that travel between MPI
// ranks (parallel/ranks.hpp): a distributed solve's broadcast, a study's gather. A field added to
// StiffnessResult must be added here too (tests/studies/result_bytes_test.cpp, and the outputs
// compared on 1, 2 and 3 ranks by tests/studies/ranks_identical_test.py, catch one left out).
#include "common/bytes.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::internal {

void put(ByteWriter& out, const StiffnessResult& result);
void get(ByteReader& in, StiffnessResult& result);

}  // namespace qrl::internal
