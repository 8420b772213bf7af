// The memory estimate (qrl/memory.hpp) against fresh peaks of qrl-stiffness: within ±25 % of each
// (issue 27), from lattice parameters (the fitted law) and, where CHOLMOD factorises, from the
// network itself (CHOLMOD's analysis of its Hessian).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/memory.hpp"
#include "stiffness/memory_estimate.hpp"
#include "support/enum_round_trip.hpp"

namespace {

constexpr double kKiB = 1024.0;
// The promise: each estimate within ±25 % of the measured peak.
constexpr double kLowest = 0.75, kHighest = 1.25;

struct PeakRow {
  std::map<std::string, std::string> field;
  const std::string& operator[](const std::string& key) const { return field.at(key); }
  std::string line;
};

// data/memory_peaks.csv (tools/memory_peaks.py): one row per qrl-stiffness run.
std::vector<PeakRow> read_peaks() {
  std::ifstream in(std::string(QRL_SOURCE_DIR) + "/data/memory_peaks.csv");
  std::vector<PeakRow> rows;
  std::string line;
  if (!std::getline(in, line)) return rows;
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string f; std::getline(h, f, ',');) header.push_back(f);
  while (std::getline(in, line)) {
    PeakRow row;
    row.line = line;
    std::stringstream s(line);
    for (const auto& key : header) std::getline(s, row.field[key], ',');
    rows.push_back(row);
  }
  return rows;
}

qrl::QrlParameters lattice_of(const PeakRow& row) {
  qrl::QrlParameters p;
  p.cells = std::stoi(row["cells"]);
  p.a_cut = std::stod(row["acut"]);
  p.c_phi0 = std::stod(row["cphi0"]);
  // qrl-stiffness's default L_min: 1.7, or a_cut when that is smaller and there are no angle springs.
  p.L_min = row["lmin"].empty() ? std::min(1.7, p.a_cut) : std::stod(row["lmin"]);
  return p;
}

qrl::MemoryOptions options_of(const PeakRow& row) {
  qrl::MemoryOptions o;
  o.fracture = row["method"] == "fracture";  // qrl-fracture (tools/memory_peaks.py)
  if (!o.fracture) {
    EXPECT_TRUE(qrl::from_string(row["method"], &o.method)) << row.line;
  }
  EXPECT_TRUE(qrl::from_string(row["solver"], &o.solver.solver)) << row.line;  // the names --solver takes
  o.realizations = std::stoi(row["realizations"]);
  o.threads = std::stoi(row["threads"]);
  return o;
}

// The range of estimate / peak over a test's rows, printed for the record.
struct RatioRange {
  double low = 1e300, high = 0;
  ~RatioRange() { std::printf("estimate / measured peak: %.3f ... %.3f\n", low, high); }
};

void expect_within(const qrl::MemoryEstimate& e, const PeakRow& row, const std::string& what, RatioRange& range) {
  const double measured = std::stod(row["peak_kb"]) * kKiB;
  range.low = std::min(range.low, e.resident_bytes / measured);
  range.high = std::max(range.high, e.resident_bytes / measured);
  EXPECT_GE(e.resident_bytes, kLowest * measured) << what << row.line << ": " << e.resident_bytes / measured;
  EXPECT_LE(e.resident_bytes, kHighest * measured) << what << row.line << ": " << e.resident_bytes / measured;
}

TEST(MemoryEstimate, IsWithinAQuarterOfEveryFreshPeak) {
  const auto rows = read_peaks();
  ASSERT_GE(rows.size(), 30u) << "data/memory_peaks.csv";
  bool n80 = false;
  RatioRange range;
  for (const auto& row : rows) {
    const qrl::MemoryEstimate e = qrl::estimate_memory(lattice_of(row), options_of(row));
    EXPECT_FALSE(e.factor_analysed);
    expect_within(e, row, "from the parameters: ", range);
    n80 = n80 || row["cells"] == "80";
  }
  EXPECT_TRUE(n80) << "the fit must reach N = 80";
}

// Realization 0 of seed 1 is what qrl-stiffness --realizations 1 solved: its factor's size is
// CHOLMOD's analysis of it, and the estimate stays within the quarter.
TEST(MemoryEstimate, FromTheNetworkAsksCholmodsAnalysis) {
  int analysed = 0;
  RatioRange range;
  for (const auto& row : read_peaks()) {
    if ((row["method"] != "static" && row["method"] != "fracture") || std::stoi(row["cells"]) > 10 ||
        row["realizations"] != "1")
      continue;
    const qrl::Network network = qrl::make_quasi_random_network(lattice_of(row), 0);
    const qrl::MemoryEstimate e = qrl::estimate_memory(network, options_of(row));
    EXPECT_EQ(e.factor_analysed, e.cholmod) << row.line;
    EXPECT_EQ(e.factor_bytes > 0, e.cholmod) << row.line;
    expect_within(e, row, "from the network: ", range);
    analysed += e.factor_analysed;
  }
  EXPECT_GE(analysed, 8);
}

TEST(MemoryEstimate, RoutesFollowTheSolver) {
  qrl::QrlParameters p;
  p.cells = 6;  // 2 589 unknowns: CHOLMOD by `automatic`
  qrl::MemoryOptions o;
  EXPECT_TRUE(qrl::estimate_memory(p, o).cholmod);
  EXPECT_EQ(qrl::estimate_memory(p, o).route, "static, CHOLMOD");
  o.solver.solver = qrl::LinearSolver::cg;
  EXPECT_EQ(qrl::estimate_memory(p, o).factor_bytes, 0);
  EXPECT_EQ(qrl::estimate_memory(p, o).route, "static, CG");
  p.cells = 8;  // above cg_min_unknowns: CG unless a stiffness is negative
  o.solver.solver = qrl::LinearSolver::automatic;
  EXPECT_FALSE(qrl::estimate_memory(p, o).cholmod);
  p.c_phi0 = -0.11;
  EXPECT_TRUE(qrl::estimate_memory(p, o).cholmod);
  o.method = qrl::StiffnessMethod::dynamic;
  EXPECT_EQ(qrl::estimate_memory(p, o).route, "dynamic relaxation");
  // Two realizations on two threads hold two of everything but the process itself.
  p.c_phi0 = 0;
  o = {};
  o.solver.solver = qrl::LinearSolver::cg;
  const double one = qrl::estimate_memory(p, o).resident_bytes;
  o.realizations = o.threads = 2;
  EXPECT_GT(qrl::estimate_memory(p, o).resident_bytes, 1.8 * one - 20e6);
}

TEST(MemoryEstimate, MethodNamesRoundTrip) {
  qrl::test::expect_names<qrl::StiffnessMethod>({{qrl::StiffnessMethod::static_response, "static"},
                                                 {qrl::StiffnessMethod::dynamic, "dynamic"},
                                                 {qrl::StiffnessMethod::nonlinear, "nonlinear"}},
                                                {"Static", "static_response", ""});
}

TEST(MemoryEstimate, RefusesInvalidOptions) {
  qrl::QrlParameters p;
  p.cells = 4;
  std::string why;
  qrl::MemoryOptions o;
  EXPECT_TRUE(o.is_valid(&why));
  o.realizations = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("MemoryOptions::realizations = 0"), std::string::npos) << why;
  EXPECT_THROW(qrl::estimate_memory(p, o), qrl::InvalidInput);
  o = {};
  o.threads = -1;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("MemoryOptions::threads = -1"), std::string::npos) << why;
  o = {};
  o.solver.cg_tolerance = 2;  // the solver's own options are checked too
  EXPECT_THROW(qrl::estimate_memory(p, o), qrl::InvalidInput);
  p.kdev = 1;  // and the lattice's parameters
  EXPECT_THROW(qrl::estimate_memory(p, {}), qrl::InvalidInput);
}

}  // namespace
