#pragma once
// What a run will need in memory (the library's estimate, stiffness/memory_estimate.hpp) against
// what the machine grants it, for the qrl tools: a run
// that cannot fit is refused before it starts (qrl::InvalidInput, exit code 2) with the estimate
// and what is available, instead of failing with std::bad_alloc after minutes or, under an
// address-space limit (ulimit -v), spinning forever in OpenBLAS's allocator. Also the tools'
// hard cap on --cells and their one wording of an out-of-memory failure.
#include <exception>
#include <string>

#include "stiffness/memory_estimate.hpp"

namespace qrl::internal {

// The largest --cells any tool takes: 4·200³ = 3.2e7 particles, ~2.2e11 bytes for a static
// solve by CG (estimate_memory), and at a_cut = 1.9 its ~1.3e9 Hessian blocks stay below the
// 2³¹ − 1 that the int block indices allow (N = 235 would not).
constexpr int kMaxCells = 200;
// What --cells (1..kMaxCells) must satisfy besides its range, as the tools' help and messages state it.
inline constexpr const char* kCellsCondition =
    "with N*sqrt(2) >= 2*acut, and the run's memory estimate within the machine's";

struct MemoryAvailable {
  double resident_bytes = 0;       // physical memory, or a smaller cgroup limit
  std::string resident_source;     // "physical memory" or "cgroup memory limit"
  double address_space_bytes = 0;  // RLIMIT_AS (soft) less what is mapped now; +inf if unlimited
};
MemoryAvailable memory_available();

// Throws qrl::InvalidInput ("<what> needs ~X GB …, Y GB available (…)") when the estimate exceeds
// what is available, or when the Hessian would outgrow its int indices. what: e.g. "N = 20".
void require_memory(const MemoryCase& c, const std::string& what);

// "out of memory (<e.what()>; peak resident …, … available)": the tools' message for a
// std::bad_alloc (qrl::OutOfMemory included), exit code 1.
std::string out_of_memory_message(const std::exception& e);

}  // namespace qrl::internal
