#pragma once
// qrl-bench --targets: the performance issue's cases as the user runs them, each a qrl-stiffness or
// qrl-calibrate command in a process of its own, timed from start to exit (process wall time, what
// a user waits for) with its peak resident memory, and the same commands run by an earlier build
// (--baseline DIR: its qrl-stiffness and qrl-calibrate) side by side in the same run.
#include <iosfwd>
#include <string>
#include <vector>

namespace qrl::internal {

struct BenchTarget {
  std::string name;               // e.g. "N = 20, 1 realization, 2 threads"
  std::string tool;               // "qrl-stiffness", "qrl-calibrate", "qrl-fracture" or "qrl-strength"
  std::vector<std::string> args;  // the command's options (--json and --quiet are added)
  int cells = 0;
  double target_seconds = 0;      // the target wall time
  double target_mb = 0;           // the target peak memory in MiB (its "3 GB": 3072); 0: none
};

// The cases up to max_cells (N = 20 with 2 threads and with 1, the default run of 10
// realizations, qrl-calibrate --nu 0.3, N = 40, 60, 80), all bond-only, k_dev 0.67, full C.
std::vector<BenchTarget> performance_targets(int max_cells);

// The fracture issue's cases up to max_cells (issue 26): qrl-fracture at N = 10 to failure and to the
// peak along x, the N = 10 strength study (20 directions × 5 realizations) to the peak, N = 20 to the
// peak (≤ 8 GB) and to failure; bond-only, k_dev 0.67. An earlier build without --stop-at fails the
// "to the peak" rows (its refusal is the row).
std::vector<BenchTarget> fracture_targets(int max_cells);

struct BenchTargetRow {
  BenchTarget target;
  std::string build;          // "this" or "baseline"
  double wall_seconds = 0;
  double peak_mb = 0;         // MiB, the child's ru_maxrss (as qrl-bench's other rows)
  double error_estimate = 0;  // the largest relative error estimate of C over the realizations
                              // (qrl-stiffness), over the final evaluation's (qrl-calibrate: 0),
                              // of an event's load (qrl-fracture: /certificate/max_load_error);
                              // NaN when the JSON lacks one (an earlier build's: "–" in the table)
  std::string answer;         // qrl-calibrate: the calibrated L_min / c_phi0 and the achieved nu;
                              // qrl-fracture: strength, breaks and stop; qrl-strength: the spread
                              // ("–" for what its JSON lacks)
  std::string failure;        // "" when the command exited 0 and its JSON was read; else its exit
                              // status and stderr's tail (escaped, common/text.hpp), or what in its
                              // JSON was not readable, naming the file and the key
};

// Runs the target's command with the tools in tool_dir (the environment passed on without the
// huge-page tunable that qrl's own tools set at startup, so that an earlier build runs as it
// would from a shell): the best of `repeats` runs by wall time (the machine's other load only
// ever adds to it), except for a case whose first run took over kRepeatedUpTo seconds, run once.
constexpr double kRepeatedUpTo = 20.0;
BenchTargetRow run_bench_target(const BenchTarget& target, const std::string& tool_dir, const std::string& build,
                                int repeats);

void print_bench_target_header(std::ostream& out);
void print_bench_target_row(std::ostream& out, const BenchTargetRow& row);
void write_bench_target_csv(std::ostream& out, const std::vector<BenchTargetRow>& rows);

}  // namespace qrl::internal
