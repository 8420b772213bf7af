#pragma once
// qrl-bench's command-line lists and its output: the table on stdout, one row per case, and the
// CSV of the same rows.
#include <iosfwd>
#include <string>
#include <vector>

#include "qrl_bench/bench_run.hpp"
#include "qrl/lattice.hpp"

namespace qrl::internal {

// --solvers: comma-separated route names of studies/benchmark.hpp (not "reference"), and
// dynamic-<tol> with 0 < tol < 1. Throws qrl::InvalidInput naming the bad one.
std::vector<std::string> parse_bench_solvers(const std::string& list);

// --cells: comma-separated integers 1..kMaxCells, each a valid lattice (N*sqrt(2) >= 2*acut) of
// `lattice` both without angle springs and with its c_phi0. Throws qrl::InvalidInput.
std::vector<int> parse_bench_cells(const std::string& list, const QrlParameters& lattice);

// The shared libraries of this process whose name mentions BLAS, and OpenBLAS's own description
// ("[<config>]") when it is loaded; "none found" if none.
std::string blas_in_use();

// The table: the header, then a row per case (times in s, peak memory in MiB, rel_err as
// BenchRow::error), or "<N> <solver> failed: <why>" for a failed one.
void print_bench_header(std::ostream& out);
void print_bench_row(std::ostream& out, const BenchRow& row);

// The rows (failed cases left out) as CSV, with the lattice's kdev and lmin, and cphi0 where the
// row has angle springs (else 0).
void write_bench_csv(std::ostream& out, const std::vector<BenchRow>& rows, const QrlParameters& lattice);

}  // namespace qrl::internal
