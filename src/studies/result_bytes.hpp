#pragma once
// The results that studies gather from MPI ranks (run_indexed_over_ranks), to bytes and back with
// every bit kept (a StiffnessResult: stiffness/stiffness_bytes.hpp). A field added to one of these
// structs must be added here too: tests/studies/result_bytes_test.cpp and the comparison of a
// study's outputs on 1, 2 and 3 ranks (tests/studies/ranks_identical_test.py) catch one left out.
#include "common/bytes.hpp"
#include "stiffness/stiffness_bytes.hpp"
#include "qrl/ensemble.hpp"
#include "studies/strength_study.hpp"

namespace qrl::internal {

// The moduli are not sent: get() recomputes them as analyze(stiffness), the same bits.
void put(ByteWriter& out, const RealizationResult& result);
void get(ByteReader& in, RealizationResult& result);

void put(ByteWriter& out, const StrengthRun& run);
void get(ByteReader& in, StrengthRun& run);

}  // namespace qrl::internal
