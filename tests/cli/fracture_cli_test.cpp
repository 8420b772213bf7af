// qrl-fracture and qrl-strength as a user runs them: every output written and in the documented
// form (the event CSV's columns in order, one VTK line per broken bond, the JSON summary agreeing
// with the CSV), and bad input refused with exit 2 naming the option, with nothing run.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/tool.hpp"

namespace {

using qrl_cli_test::Outcome;
using qrl_cli_test::run_tool;
using qrl_cli_test::TempDir;

const std::string kFracture = QRL_BINARY_DIR "/qrl-fracture";
const std::string kStrength = QRL_BINARY_DIR "/qrl-strength";

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Outcome run(const TempDir& dir, const std::string& program, const std::vector<std::string>& args) {
  return run_tool(args, dir.path().string(), {}, std::chrono::seconds(120), program);
}

TEST(FractureTool, WritesEveryOutput) {
  TempDir dir;
  const Outcome o = run(dir, kFracture, {"--cells", "3", "--direction", "1,1,0", "--csv", "events.csv",
                                         "--vtk", "crack.vtk", "--json", "summary.json", "--plot",
                                         "curve.png", "--quiet"});
  ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  const std::string csv = read(dir / "events.csv");
  ASSERT_EQ(csv.rfind("event,bond,i,j,load,strain_m,stress_m,modulus,", 0), 0u) << csv.substr(0, 200);
  long rows = 0;
  double largest_stress = 0;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    ++rows;
    std::vector<std::string> cells;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    largest_stress = std::max(largest_stress, std::stod(cells[6]));
  }
  const auto summary = nlohmann::json::parse(read(dir / "summary.json"));
  EXPECT_EQ(summary["breaks_to_failure"].get<long>(), rows);
  EXPECT_EQ(summary["stop_reason"], "modulus");
  EXPECT_DOUBLE_EQ(summary["strength"].get<double>(), largest_stress);  // %.17g: exact round trip
  EXPECT_EQ(summary["model"]["load"], "stress");
  const std::string vtk = read(dir / "crack.vtk");
  EXPECT_NE(vtk.find("LINES " + std::to_string(rows) + " " + std::to_string(3 * rows)), std::string::npos);
  EXPECT_EQ(read(dir / "curve.png").substr(1, 3), "PNG");
}

// Issue 26: a run stopped by --max-breaks has not failed, and says so: the text "not failed"
// instead of "breaks to failure", and the JSON failed = false, breaks = 5, breaks_to_failure null.
TEST(FractureTool, MaxBreaksIsNotFailure) {
  TempDir dir;
  const Outcome o = run(dir, kFracture, {"--cells", "3", "--max-breaks", "5", "--json", "s.json", "--quiet"});
  ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  EXPECT_NE(o.out.find("stopped after 5 breaks (max breaks); not failed"), std::string::npos) << o.out;
  EXPECT_EQ(o.out.find("breaks to failure"), std::string::npos) << o.out;
  const auto j = nlohmann::json::parse(read(dir / "s.json"));
  EXPECT_EQ(j["stop_reason"], "max breaks");
  EXPECT_EQ(j["failed"], false);
  EXPECT_EQ(j["breaks"].get<long>(), 5);
  EXPECT_TRUE(j["breaks_to_failure"].is_null()) << j["breaks_to_failure"];
  EXPECT_EQ(j["model"]["stop_at"], "failure");
}

// --stop-at peak: the strength of the run to failure, bit for bit (%.17g in the JSON), in fewer
// breaks, "past peak" and not failed; the run to failure says failed, with breaks_to_failure.
TEST(FractureTool, StopAtPeakGivesTheStrengthOfTheRunToFailure) {
  TempDir dir;
  for (const std::string rule : {"failure", "peak"}) {
    const Outcome o = run(dir, kFracture, {"--cells", "3", "--direction", "1,2,0.5", "--stop-at", rule,
                                           "--json", rule + ".json", "--quiet"});
    ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  }
  const auto failure = nlohmann::json::parse(read(dir / "failure.json"));
  const auto peak = nlohmann::json::parse(read(dir / "peak.json"));
  EXPECT_EQ(failure["failed"], true);
  EXPECT_EQ(failure["breaks_to_failure"].get<long>(), failure["breaks"].get<long>());
  EXPECT_EQ(peak["stop_reason"], "past peak");
  EXPECT_EQ(peak["failed"], false);
  EXPECT_TRUE(peak["breaks_to_failure"].is_null());
  EXPECT_EQ(peak["model"]["stop_at"], "peak");
  EXPECT_EQ(peak["strength"].get<double>(), failure["strength"].get<double>());
  EXPECT_EQ(peak["breaks_to_peak"].get<long>(), failure["breaks_to_peak"].get<long>());
  EXPECT_LT(peak["breaks"].get<long>(), failure["breaks"].get<long>());
}

TEST(FractureTool, RoutesPrintTheSameEvents) {
  TempDir dir;
  for (const std::string route : {"update", "refactorize"}) {
    const Outcome o = run(dir, kFracture, {"--cells", "3", "--max-breaks", "30", "--route", route, "--csv",
                                           route + ".csv", "--quiet"});
    ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  }
  auto bonds = [&](const std::string& name) {
    std::vector<std::string> out;
    std::istringstream lines(read(dir / name));
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line)) out.push_back(line.substr(0, line.find(',', line.find(',') + 1)));
    return out;
  };
  EXPECT_EQ(bonds("update.csv"), bonds("refactorize.csv"));
  EXPECT_EQ(bonds("update.csv").size(), 30u);
}

void expect_refused(const std::string& program, const std::vector<std::string>& args, const std::string& message) {
  TempDir dir;
  const Outcome o = run(dir, program, args);
  EXPECT_TRUE(o.exited && o.exit_code == 2) << o.describe();
  EXPECT_NE(o.err.find(message), std::string::npos) << message << "\n" << o.describe();
  EXPECT_EQ(o.out, "") << "ran after refusing";
}

TEST(FractureTool, RefusesBadInput) {
  expect_refused(kFracture, {"--direction", "0,0,0"}, "direction");
  expect_refused(kFracture, {"--direction", "1,2"}, "--direction '1,2': expected three numbers");
  expect_refused(kFracture, {"--direction", "1,x,0"}, "--direction");
  expect_refused(kFracture, {"--break-strain", "0"}, "--break-strain = '0' is out of range: allowed is 0 < eps_c < 1");
  expect_refused(kFracture, {"--stop-fraction", "2"}, "--stop-fraction = '2' is out of range");
  expect_refused(kFracture, {"--max-breaks", "0"}, "--max-breaks = '0' is out of range");
  expect_refused(kFracture, {"--load", "shear"}, "--load");
  expect_refused(kFracture, {"--route", "guess"}, "--route");
  expect_refused(kFracture, {"--stop-at", "crack"}, "--stop-at");
  expect_refused(kStrength, {"--stop-at", "crack"}, "--stop-at");
  expect_refused(kFracture, {"--network", "absent.qrl"}, "absent.qrl");
  expect_refused(kFracture, {"--csv", "a.csv", "--json", "a.csv"}, "a.csv");
  expect_refused(kFracture, {"--cells", "1"}, "cells");
  expect_refused(kStrength, {"--realizations", "0"}, "--realizations = '0' is out of range");
  expect_refused(kStrength, {"--random-directions", "-1"}, "--random-directions");
  expect_refused(kStrength, {"--csv", "same", "--plot", "same"}, "same");
  // Issue 25: the stated range is the one checked (was "integer >= 1" for a value that is).
  expect_refused(kFracture, {"--max-breaks", "2147483648"},
                 "--max-breaks = '2147483648' is out of range: allowed is integer 1..2147483647");
  expect_refused(kStrength, {"--random-directions", "100000000"},
                 "--random-directions = '100000000' is out of range: allowed is integer 0..100000");
  expect_refused(kStrength, {"--realizations", "100000000"},
                 "--realizations = '100000000' is out of range: allowed is integer 1..100000");
}

// Issue 25: without angle springs L_min does nothing, so the default --lmin (1.7) follows a
// smaller --acut here as in qrl-stiffness; with them it is refused as the default it is.
TEST(FractureTool, DefaultLminFollowsASmallerAcut) {
  TempDir dir;
  const Outcome fracture = run(dir, kFracture, {"--cells", "3", "--acut", "1.5", "--max-breaks", "3",
                                                "--json", "f.json", "--quiet"});
  ASSERT_TRUE(fracture.exited && fracture.exit_code == 0) << fracture.describe();
  EXPECT_EQ(nlohmann::json::parse(read(dir / "f.json"))["parameters"]["lmin"].get<double>(), 1.5);
  const Outcome strength = run(dir, kStrength, {"--cells", "3", "--acut", "1.5", "--realizations", "1",
                                                "--random-directions", "0", "--stop-fraction", "0.5", "--quiet"});
  EXPECT_TRUE(strength.exited && strength.exit_code == 0) << strength.describe();
  expect_refused(kFracture, {"--cells", "3", "--acut", "1.5", "--cphi0", "0.1"},
                 "--lmin defaults to 1.7 (d), above --acut = 1.5 with angle springs");
  expect_refused(kStrength, {"--cells", "3", "--acut", "1.5", "--cphi0", "0.1"},
                 "--lmin defaults to 1.7 (d), above --acut = 1.5 with angle springs");
}

TEST(StrengthTool, ReportsTheSpreadOverDirections) {
  TempDir dir;
  // --stop-fraction 0.5: the peak comes long before (after ~5 % of the breaks to failure), and
  // the test stays short under the sanitizers.
  const Outcome o = run(dir, kStrength, {"--cells", "3", "--realizations", "2", "--random-directions", "1",
                                         "--stop-fraction", "0.5", "--json", "s.json", "--csv", "s.csv", "--quiet"});
  ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  const auto j = nlohmann::json::parse(read(dir / "s.json"));
  ASSERT_EQ(j["directions"].size(), 14u);  // 3 + 6 + 4 symmetry directions and 1 random
  double lowest = 1e300, highest = 0;
  for (const auto& d : j["directions"]) {
    lowest = std::min(lowest, d["strength_mean"].get<double>());
    highest = std::max(highest, d["strength_mean"].get<double>());
  }
  EXPECT_NEAR(j["spread"]["max_over_min_of_means"].get<double>(), highest / lowest, 1e-12 * highest / lowest);
  long rows = -1;  // the header
  std::istringstream lines(read(dir / "s.csv"));
  for (std::string line; std::getline(lines, line);) ++rows;
  EXPECT_EQ(rows, 28);  // 14 directions x 2 realizations
  // Issue 26: the default --stop-at peak; the CSV keeps its columns and adds breaks and failed
  // before seconds; breaks_to_failure is empty when the run did not fail.
  EXPECT_EQ(j["model"]["stop_at"], "peak");
  EXPECT_EQ(j["stops"]["runs"].get<long>(), 28);
  std::istringstream table(read(dir / "s.csv"));
  std::string header, first;
  std::getline(table, header);
  std::getline(table, first);
  EXPECT_EQ(header, "direction,label,mx,my,mz,realization,strength,strain_at_peak,breaks_to_peak,"
                    "breaks_to_failure,initial_modulus,rattlers,stop_reason,breaks,failed,seconds");
  std::vector<std::string> cells;
  std::stringstream fields(first);
  for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
  ASSERT_EQ(cells.size(), 16u) << first;
  const bool failed = cells[14] == "true";
  EXPECT_EQ(failed, cells[12] == "modulus" || cells[12] == "no bond in tension") << first;
  EXPECT_EQ(cells[9].empty(), !failed) << first;
  if (failed) {
    EXPECT_EQ(cells[9], cells[13]) << first;
  }
}

TEST(StrengthTool, GivesTheSameBitsOnAnyThreadCount) {
  TempDir dir;
  auto runs = [&](const std::string& threads) {
    const Outcome o = run(dir, kStrength, {"--cells", "3", "--realizations", "1", "--random-directions", "0",
                                           "--stop-fraction", "0.5", "--threads", threads, "--csv",
                                           threads + ".csv", "--quiet"});
    EXPECT_TRUE(o.exited && o.exit_code == 0) << o.describe();
    std::string text;  // every column but the last (seconds)
    std::istringstream lines(read(dir / (threads + ".csv")));
    for (std::string line; std::getline(lines, line);) text += line.substr(0, line.rfind(',')) + "\n";
    return text;
  };
  const std::string one = runs("1");
  EXPECT_EQ(one, runs("2"));
  EXPECT_GT(one.size(), 500u);
}

}  // namespace
