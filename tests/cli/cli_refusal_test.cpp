// qrl-stiffness refuses bad input instead of obeying it (issue 8, README "Exit codes"): every value
// at and beyond each option's boundary and every malformed network file ends with exit code 2, a
// message that names the option (or the file and its line) and what is allowed, and no output:
// --json and --write-network files that already exist keep their content, nothing new appears in
// the folder (no temporary file either). Values exactly at a boundary are accepted.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/tool.hpp"
#include "fuzz/cli_options_check.hpp"

namespace {

using qrl_cli_test::names_in;
using qrl_cli_test::run_tool;
using qrl_cli_test::slurp;
using qrl_cli_test::spit;
using qrl_cli_test::TempDir;

const std::string kOldJson = "{\"old\": \"results that must survive\"}\n";
const std::string kOldNetwork = "# an old network file that must survive\n";

struct Refusal {
  const char* name;                   // the test's name
  std::vector<std::string> args;      // besides --json out.json --write-network net.txt
  std::vector<std::string> messages;  // each must appear in stderr
  std::string network = "";           // written to in.qrl when given
};

std::ostream& operator<<(std::ostream& os, const Refusal& r) { return os << r.name; }

// A valid network of three particles (lines: 1 header, 2 box, 3 particles, 4-6 positions,
// 7 bonds, 8-10 bonds, 11 angles, 12 angle); `line` (1-based) replaced by `replacement`.
std::string network_with(int line, const std::string& replacement) {
  const std::vector<std::string> lines = {
      "# qrl-network v1",        "box 10 10 10", "particles 3", "1 1 1", "2 1 1", "1 2 1",
      "bonds 3",                 "0 1 1 1",      "0 2 1 1",     "1 2 1.4142135623730951 0.7",
      "angles 1",                "0 1 2 1.5707963267948966 0.5"};
  std::string text;
  for (int n = 1; n <= static_cast<int>(lines.size()); ++n)
    text += (n == line ? replacement : lines[n - 1]) + "\n";
  return text;
}

class Refuses : public ::testing::TestWithParam<Refusal> {};

TEST_P(Refuses, WithExitCode2AMessageAndNoOutput) {
  const Refusal& r = GetParam();
  TempDir dir;
  spit(dir / "out.json", kOldJson);
  spit(dir / "net.txt", kOldNetwork);
  std::set<std::string> expected_names = {"out.json", "net.txt"};
  if (!r.network.empty()) {
    spit(dir / "in.qrl", r.network);
    expected_names.insert("in.qrl");
  }
  // The outputs first, so that a case may end with an option that lacks its value.
  std::vector<std::string> args = {"--json", "out.json", "--write-network", "net.txt", "--quiet"};
  args.insert(args.end(), r.args.begin(), r.args.end());
  const auto o = run_tool(args, dir.path().string());
  ASSERT_TRUE(o.exited && o.exit_code == 2) << o.describe();
  for (const auto& m : r.messages) EXPECT_NE(o.err.find(m), std::string::npos) << m << "\n" << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_EQ(slurp(dir / "out.json"), kOldJson);
  EXPECT_EQ(slurp(dir / "net.txt"), kOldNetwork);
  EXPECT_EQ(names_in(dir.path()), expected_names);
}

// Generated lattices: --cells 3 --realizations 1 keeps every run that would be accepted tiny.
const std::vector<std::string> kSmall = {"--cells", "3", "--realizations", "1"};
std::vector<std::string> small(std::vector<std::string> extra) {
  std::vector<std::string> args = kSmall;
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

const char* const kCellsRange = "allowed is integer 1..200 with N*sqrt(2) >= 2*acut";
const char* const kKdevRange = "allowed is 0 <= kdev < 1";
const char* const kSeedRange = "allowed is an integer 0 .. 18446744073709551615";

INSTANTIATE_TEST_SUITE_P(
    Options, Refuses,
    ::testing::Values(
        Refusal{"CellsZero", {"--cells", "0"}, {"--cells = '0' is out of range", kCellsRange}},
        Refusal{"CellsNegative", {"--cells", "-1"}, {"--cells = '-1' is out of range", kCellsRange}},
        Refusal{"CellsAboveMaximum", {"--cells", "201"}, {"--cells = '201' is out of range", kCellsRange}},
        Refusal{"CellsBeyondLong", {"--cells", "99999999999999999999"}, {"--cells", "is out of range", kCellsRange}},
        Refusal{"CellsFraction", {"--cells", "3.5"}, {"--cells = '3.5' is not an integer", kCellsRange}},
        Refusal{"CellsText", {"--cells", "three"}, {"--cells = 'three' is not an integer", kCellsRange}},
        Refusal{"CellsEmpty", {"--cells", ""}, {"--cells = '' is empty", kCellsRange}},
        Refusal{"CellsTrailingSpace", {"--cells", "3 "}, {"--cells = '3 ' is not an integer"}},
        // Box side 2*sqrt(2) = 2.83 < 2*acut = 3.8: the cross-option check of the lattice.
        Refusal{"CellsTooFewForTheCutoff", {"--cells", "2"}, {"cells = 2 is out of range", "2*a_cut"}},
        Refusal{"CellsMissingValue", {"--cells"}, {"--cells: 1 required INT missing"}},
        Refusal{"KdevNegative", small({"--kdev", "-0.01"}), {"--kdev = '-0.01' is out of range", kKdevRange}},
        Refusal{"KdevOne", small({"--kdev", "1"}), {"--kdev = '1' is out of range", kKdevRange}},
        Refusal{"KdevNaN", small({"--kdev", "nan"}), {"--kdev = 'nan' is not a finite number", kKdevRange}},
        Refusal{"KdevInf", small({"--kdev", "inf"}), {"--kdev = 'inf' is not a finite number", kKdevRange}},
        Refusal{"KdevOverflow", small({"--kdev", "1e999"}), {"--kdev = '1e999' is not a finite number", kKdevRange}},
        Refusal{"AcutZero", small({"--acut", "0"}), {"--acut = '0' is out of range", "allowed is acut > 0"}},
        Refusal{"AcutNegative", small({"--acut", "-1.9"}), {"--acut = '-1.9'", "allowed is acut > 0"}},
        Refusal{"CLZero", small({"--cL", "0"}), {"--cL = '0' is out of range", "allowed is 1e-50 <= cL <= 1e50"}},
        Refusal{"DZero", small({"--d", "0"}), {"--d = '0' is out of range", "allowed is 1e-50 <= d <= 1e50"}},
        Refusal{"DNegative", small({"--d", "-1"}), {"--d = '-1' is out of range", "allowed is 1e-50 <= d <= 1e50"}},
        Refusal{"MassZero", small({"--mass", "0"}), {"--mass = '0' is out of range", "allowed is mass > 0"}},
        Refusal{"MassNegativeTiny", small({"--mass", "-1e-300"}), {"--mass = '-1e-300'", "allowed is mass > 0"}},
        Refusal{"CLHuge", small({"--cL", "1e200"}), {"--cL = '1e200' is out of range", "allowed is 1e-50 <= cL <= 1e50"}},
        Refusal{"DHuge", small({"--d", "1e160"}), {"--d = '1e160' is out of range", "allowed is 1e-50 <= d <= 1e50"}},
        Refusal{"DTiny", small({"--d", "1e-150"}), {"--d = '1e-150' is out of range", "allowed is 1e-50 <= d <= 1e50"}},
        Refusal{"Cphi0NaN", small({"--cphi0", "NaN"}), {"--cphi0 = 'NaN' is not a finite number", "allowed is -1e8 <= cphi0 <= 1e8"}},
        Refusal{"Cphi0Inf", small({"--cphi0", "-inf"}), {"--cphi0 = '-inf' is not a finite number"}},
        Refusal{"LminNegative", small({"--lmin", "-0.1"}), {"--lmin = '-0.1' is out of range", "allowed is 0 <= lmin <= acut"}},
        // lmin > acut is the cross-option check of the lattice.
        Refusal{"LminAboveAcut", small({"--lmin", "1.9000001"}), {"lmin = 1.9000001 is out of range", "allowed is 0 <= L_min <= a_cut"}},
        Refusal{"SeedNegative", small({"--seed", "-1"}), {"--seed = '-1' is not a non-negative integer", kSeedRange}},
        Refusal{"SeedBeyondUint64", small({"--seed", "18446744073709551616"}), {"--seed = '18446744073709551616' is out of range", kSeedRange}},
        Refusal{"SeedFraction", small({"--seed", "1.5"}), {"--seed = '1.5'", kSeedRange}},
        Refusal{"RealizationsZero", {"--cells", "3", "--realizations", "0"}, {"--realizations = '0' is out of range", "allowed is integer 1..1000000"}},
        Refusal{"RealizationsAboveMaximum", {"--cells", "3", "--realizations", "1000001"}, {"--realizations = '1000001' is out of range", "allowed is integer 1..1000000"}},
        // Issue 25: refused as "integer >= 1", which it is; the message states the range checked.
        Refusal{"RealizationsFarAboveMaximum", {"--cells", "3", "--realizations", "100000000"}, {"--realizations = '100000000' is out of range: allowed is integer 1..1000000"}},
        Refusal{"ThreadsNegative", small({"--threads", "-1"}), {"--threads = '-1' is out of range", "allowed is integer 0..4096"}},
        Refusal{"ThreadsAboveMaximum", small({"--threads", "4097"}), {"--threads = '4097' is out of range", "allowed is integer 0..4096"}},
        Refusal{"ThreadsFarAboveMaximum", small({"--threads", "100000"}), {"--threads = '100000' is out of range: allowed is integer 0..4096"}},
        Refusal{"CgTolZero", small({"--cg-tol", "0"}), {"--cg-tol = '0' is out of range", "allowed is 0 < cg-tol < 1"}},
        Refusal{"CgTolOne", small({"--cg-tol", "1"}), {"--cg-tol = '1' is out of range", "allowed is 0 < cg-tol < 1"}},
        Refusal{"ComponentsUnknown", small({"--components", "some"}), {"--components", "all", "cubic"}},
        Refusal{"SolverUnknown", small({"--solver", "lu"}), {"--solver", "cholmod", "cg"}},
        Refusal{"MethodUnknown", small({"--method", "md"}), {"--method", "static", "dynamic"}},
        Refusal{"UnknownOption", small({"--cell", "3"}), {"--cell"}},
        Refusal{"StrainZero", small({"--method", "dynamic", "--strain", "0"}), {"--strain = '0' is out of range", "allowed is 0 < strain <= 0.1"}},
        Refusal{"StrainAboveMaximum", small({"--method", "dynamic", "--strain", "0.10000000001"}), {"--strain = '0.10000000001' is out of range", "0 < strain <= 0.1"}},
        Refusal{"TolZero", small({"--method", "dynamic", "--tol", "0"}), {"--tol = '0' is out of range", "allowed is 0 < tol < 1"}},
        Refusal{"TolOne", small({"--method", "nonlinear", "--tol", "1"}), {"--tol = '1' is out of range"}},
        Refusal{"MaxStepsBelowMinimum", small({"--method", "dynamic", "--max-steps", "999"}), {"--max-steps = '999' is out of range", "allowed is integer 1000..2147483647"}},
        Refusal{"MaxStepsBeyondInt", small({"--method", "dynamic", "--max-steps", "2147483648"}), {"--max-steps = '2147483648' is out of range: allowed is integer 1000..2147483647"}},
        Refusal{"StrainWithStatic", small({"--strain", "1e-4"}), {"--strain applies to --method dynamic or nonlinear only"}},
        Refusal{"NetworkWithGeneratorOptions", {"--network", "in.qrl", "--cells", "3", "--kdev", "0.5"}, {"--network conflicts with --cells, --kdev"}, network_with(0, "")},
        Refusal{"NetworkMissing", {"--network", "missing.qrl"}, {"cannot open network file 'missing.qrl'"}}),
    [](const ::testing::TestParamInfo<Refusal>& info) { return std::string(info.param.name); });

// Network files (conventions §5): the message names the file and, for a problem of one record, its line.
INSTANTIATE_TEST_SUITE_P(
    NetworkFiles, Refuses,
    ::testing::Values(
        // 10^12 is refused on its line, before anything is allocated for it.
        Refusal{"TeraParticles", {"--network", "in.qrl"}, {"in.qrl:3: expected an integer count 0 <= count <= 1000000000 after 'particles', got '1000000000000'"}, network_with(3, "particles 1000000000000")},
        Refusal{"TeraBonds", {"--network", "in.qrl"}, {"in.qrl:7: expected an integer count", "'1000000000000'"}, network_with(7, "bonds 1000000000000")},
        // Within the cap but not in the file: fails at the end of the file, as fast.
        Refusal{"GigaParticlesAnnounced", {"--network", "in.qrl"}, {"in.qrl:", "expected 999999999 particle lines (announced on line 3)"}, network_with(3, "particles 999999999")},
        Refusal{"NegativeRestLength", {"--network", "in.qrl"}, {"in.qrl:9: expected rest length r0 of bond 1 > 0, got '-1'"}, network_with(9, "0 2 -1 1")},
        Refusal{"ZeroRestLength", {"--network", "in.qrl"}, {"in.qrl:9: expected rest length r0 of bond 1 > 0, got '0'"}, network_with(9, "0 2 0 1")},
        // Both ends at one place: a bond of current length 0 has no direction.
        Refusal{"ZeroCurrentLength", {"--network", "in.qrl"}, {"in.qrl:8: bond 0: particles 0 and 1 are at the same position"}, network_with(5, "1 1 1")},
        Refusal{"NaNPosition", {"--network", "in.qrl"}, {"in.qrl:5: expected a finite number", "y of particle 1, got 'nan'"}, network_with(5, "2 nan 1")},
        Refusal{"InfBox", {"--network", "in.qrl"}, {"in.qrl:2: expected a finite number", "box side Lz, got 'inf'"}, network_with(2, "box 10 10 inf")},
        Refusal{"NaNBondStiffness", {"--network", "in.qrl"}, {"in.qrl:8: expected a finite number", "stiffness k of bond 0, got 'NaN'"}, network_with(8, "0 1 1 NaN")},
        Refusal{"InfAngleStiffness", {"--network", "in.qrl"}, {"in.qrl:12: expected a finite number", "stiffness kphi of angle 0, got '-inf'"}, network_with(12, "0 1 2 1.5 -inf")},
        Refusal{"NaNRestAngle", {"--network", "in.qrl"}, {"in.qrl:12: expected a finite number", "rest angle theta0 of angle 0, got 'nan'"}, network_with(12, "0 1 2 nan 1")},
        Refusal{"DuplicateBond", {"--network", "in.qrl"}, {"in.qrl:9: bond 1: joins particles 0 and 1 like bond 0: allowed is one bond per pair"}, network_with(9, "1 0 1 1")},
        Refusal{"BondLongerThanHalfTheBox", {"--network", "in.qrl"}, {"in.qrl:10: expected rest length r0 of bond 2 < 5 (half the smallest box side"}, network_with(10, "1 2 5 1")},
        // Particle 2 at (1, 6.5, 5) is 6.02 from particle 0 (minimum image (0, -4.5, 4)).
        Refusal{"BondCurrentlyLongerThanHalfTheBox", {"--network", "in.qrl"}, {"in.qrl:9: expected current length of bond 1 < 5", "got 6.020797289396148"}, network_with(6, "1 6.5 5")},
        Refusal{"NegativeBox", {"--network", "in.qrl"}, {"in.qrl:2: expected box side Lz > 0, got '-1'"}, network_with(2, "box 10 10 -1")},
        Refusal{"BondInASmallBox", {"--network", "in.qrl"}, {"in.qrl:8: expected rest length r0 of bond 0 < 0.95"}, network_with(2, "box 10 10 1.9")},
        // Arms that coincide: the same particle twice, or two particles in the same direction.
        Refusal{"AngleArmsSameParticle", {"--network", "in.qrl"}, {"in.qrl:12: expected three different particles in angle 0, got i = 0, j = 2, k = 2"}, network_with(12, "0 2 2 1.5 0.5")},
        Refusal{"AngleArmsSameDirection", {"--network", "in.qrl"}, {"in.qrl:12: angle 0: current angle 0 rad", "allowed is 1e-6 < angle < pi - 1e-6"}, network_with(6, "3 1 1")},
        Refusal{"RestAngleZero", {"--network", "in.qrl"}, {"in.qrl:12: expected rest angle theta0 of angle 0 in radians with 1e-6 < theta0 < pi - 1e-6"}, network_with(12, "0 1 2 0 0.5")},
        // Springs not at rest: found after reading, still named by their line (issue 11 §5).
        Refusal{"BondNotAtRest", {"--network", "in.qrl"}, {"in.qrl:8: bond 0 (0-1) is not at rest: length 1 vs rest length 1.5"}, network_with(8, "0 1 1.5 1")},
        Refusal{"BondNotAtRestAfterAComment", {"--network", "in.qrl"}, {"in.qrl:12: bond 2 (1-2) is not at rest"}, network_with(10, "# a comment\n\n1 2 1.5 0.7")},
        Refusal{"AngleNotAtRest", {"--network", "in.qrl"}, {"in.qrl:12: angle spring 0 (vertex 0, arms 1 and 2) is not at rest"}, network_with(12, "0 1 2 1.2 0.5")},
        Refusal{"BinaryGarbage", {"--network", "in.qrl"}, {"in.qrl:1: expected text (a qrl-network v1 file), got the byte \\x7f at column 1"}, std::string("\x7f" "ELF\x01\x02\x01", 7) + "\n"},
        Refusal{"EmptyFile", {"--network", "in.qrl"}, {"in.qrl:1: expected 'box Lx Ly Lz', got the end of the file"}, "\n"}),
    [](const ::testing::TestParamInfo<Refusal>& info) { return std::string(info.param.name); });

// The boundaries themselves are allowed: the same command with the value at its limit runs and
// writes its files (which also shows that the refusals above are not refusals of the setup).
struct Accepted {
  const char* name;
  std::vector<std::string> args;
};
std::ostream& operator<<(std::ostream& os, const Accepted& a) { return os << a.name; }

class Accepts : public ::testing::TestWithParam<Accepted> {};

TEST_P(Accepts, AndWritesItsOutputsInPlace) {
  TempDir dir;
  spit(dir / "out.json", kOldJson);
  spit(dir / "net.txt", kOldNetwork);
  std::vector<std::string> args = GetParam().args;
  for (const char* a : {"--json", "out.json", "--write-network", "net.txt", "--quiet"})
    args.push_back(a);
  const auto o = run_tool(args, dir.path().string());
  ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  const std::string json = slurp(dir / "out.json");
  EXPECT_NE(json, kOldJson);
  EXPECT_NE(json.find("\"realizations\""), std::string::npos);
  EXPECT_EQ(slurp(dir / "net.txt").rfind("# qrl-network v1\n", 0), 0u);
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"out.json", "net.txt"}));
}

INSTANTIATE_TEST_SUITE_P(
    Boundaries, Accepts,
    ::testing::Values(Accepted{"SmallestCellsForTheCutoff", {"--cells", "3", "--realizations", "1"}},
                      Accepted{"KdevZero", small({"--kdev", "0"})},
                      Accepted{"LminEqualToAcut", small({"--acut", "1.9", "--lmin", "1.9", "--cphi0", "0.1"})},
                      Accepted{"LminZero", small({"--lmin", "0", "--cphi0", "0.05"})},
                      Accepted{"LargestSeed", small({"--seed", "18446744073709551615"})},
                      Accepted{"SeedZero", small({"--seed", "0"})},
                      Accepted{"ThreadsZero", {"--cells", "3", "--realizations", "2", "--threads", "0"}},
                      Accepted{"MoreThreadsThanRealizations", {"--cells", "3", "--realizations", "2", "--threads", "4096"}},
                      Accepted{"TinyPositiveCgTol", small({"--solver", "cg", "--cg-tol", "1e-12"})},
                      Accepted{"PlusSignAndExponent", small({"--kdev", "+5e-1", "--cL", "2E0"})}),
    [](const ::testing::TestParamInfo<Accepted>& info) { return std::string(info.param.name); });

// A refusal of the network file happens before any output: also with every exporter requested.
TEST(RefusesNetworkFile, WritesNoExportEither) {
  TempDir dir;
  spit(dir / "in.qrl", network_with(9, "1 0 1 1"));
  for (const char* f : {"out.json", "net.txt", "out.lammps", "out.xyz", "out.vtk"}) spit(dir / f, kOldJson);
  const auto o = run_tool({"--network", "in.qrl", "--json", "out.json", "--write-network", "net.txt",
                           "--write-lammps", "out.lammps", "--write-xyz", "out.xyz", "--write-vtk",
                           "out.vtk", "--quiet"},
                          dir.path().string());
  ASSERT_TRUE(o.exited && o.exit_code == 2) << o.describe();
  for (const char* f : {"out.json", "net.txt", "out.lammps", "out.xyz", "out.vtk"})
    EXPECT_EQ(slurp(dir / f), kOldJson) << f;
  EXPECT_EQ(names_in(dir.path()).size(), 6u);
}

// Outputs never destroy (issue 11): an output that is an input or another output, an empty name,
// a value that looks like an option, a directory or a missing folder is refused with exit code 2
// before any work, by every tool, and every file in the folder stays as it was. The folder holds
// in.qrl (a network), old.json, old.csv and link.qrl -> in.qrl.
struct PathRefusal {
  const char* name;
  const char* tool;
  std::vector<std::string> args;
  std::string message;
};
std::ostream& operator<<(std::ostream& os, const PathRefusal& r) { return os << r.name; }

class RefusesFilePath : public ::testing::TestWithParam<PathRefusal> {};

TEST_P(RefusesFilePath, WithExitCode2BeforeAnyWorkAndTouchesNothing) {
  const PathRefusal& r = GetParam();
  TempDir dir;
  const std::string network = network_with(0, "");
  spit(dir / "in.qrl", network);
  spit(dir / "old.json", kOldJson);
  spit(dir / "old.csv", "old,csv\n");
  std::filesystem::create_symlink("in.qrl", dir / "link.qrl");
  // A tool that did not refuse would compute (seconds to minutes): the limit ends it.
  const auto o = run_tool(r.args, dir.path().string(), {}, std::chrono::seconds(60),
                          qrl_cli_test::tool_path(r.tool));
  ASSERT_TRUE(o.exited && o.exit_code == 2) << o.describe();
  EXPECT_NE(o.err.find(r.message), std::string::npos) << r.message << "\n" << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_EQ(slurp(dir / "in.qrl"), network);
  EXPECT_EQ(slurp(dir / "old.json"), kOldJson);
  EXPECT_EQ(slurp(dir / "old.csv"), "old,csv\n");
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "link.qrl"));
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"in.qrl", "old.json", "old.csv", "link.qrl"}));
}

const std::vector<std::string> kSweep = {"--param", "kdev", "--values", "0.3", "--cells", "3",
                                         "--realizations", "1", "-q"};
std::vector<std::string> sweep(std::vector<std::string> extra) {
  std::vector<std::string> args = kSweep;
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

INSTANTIATE_TEST_SUITE_P(
    Outputs, RefusesFilePath,
    ::testing::Values(
        PathRefusal{"StiffnessJsonIsTheNetwork", "qrl-stiffness", {"--network", "in.qrl", "--json", "in.qrl"},
                    "--json = 'in.qrl' is the input --network 'in.qrl': writing it would destroy the input"},
        PathRefusal{"StiffnessDotSlashIsTheSameFile", "qrl-stiffness", {"--network", "in.qrl", "--write-network", "./in.qrl"},
                    "--write-network = './in.qrl' is the input --network 'in.qrl'"},
        PathRefusal{"StiffnessALinkToTheNetwork", "qrl-stiffness", {"--network", "in.qrl", "--write-vtk", "link.qrl"},
                    "--write-vtk = 'link.qrl' is the input --network 'in.qrl'"},
        PathRefusal{"StiffnessTwoOutputsTheSame", "qrl-stiffness", small({"--json", "old.json", "--write-xyz", "old.json"}),
                    "--write-xyz = 'old.json' is the same file as --json 'old.json'"},
        PathRefusal{"StiffnessTwoOutputsTheSameFile", "qrl-stiffness", small({"--json", "old.json", "--history", "./old.json", "--method", "dynamic"}),
                    "--history = './old.json' is the same file as --json 'old.json'"},
        PathRefusal{"StiffnessEmptyNetwork", "qrl-stiffness", {"--network", "", "-q"}, "--network is empty: allowed is a file name"},
        PathRefusal{"StiffnessEmptyJson", "qrl-stiffness", small({"--json", ""}), "--json is empty: allowed is a file name"},
        PathRefusal{"StiffnessEmptyWriteNetwork", "qrl-stiffness", small({"--write-network", ""}), "--write-network is empty"},
        PathRefusal{"StiffnessJsonLooksLikeAnOption", "qrl-stiffness", small({"--json", "-q"}),
                    "--json = '-q' looks like an option, not a file name: allowed is a file name (write ./-q"},
        PathRefusal{"StiffnessJsonDash", "qrl-stiffness", small({"--json", "-"}), "--json = '-': allowed is a file name"},
        PathRefusal{"StiffnessJsonIsADirectory", "qrl-stiffness", small({"--json", "."}), "--json = '.' is a directory"},
        PathRefusal{"StiffnessJsonInAMissingFolder", "qrl-stiffness", small({"--json", "no/such/out.json"}),
                    "--json = 'no/such/out.json': the folder 'no/such' does not exist"},
        PathRefusal{"SweepCsvLooksLikeAnOption", "qrl-sweep", sweep({"--csv", "--quiet"}), "--csv = '--quiet' looks like an option"},
        PathRefusal{"SweepTwoOutputsTheSame", "qrl-sweep", sweep({"--csv", "old.csv", "--realizations-csv", "./old.csv"}),
                    "--realizations-csv = './old.csv' is the same file as --csv 'old.csv'"},
        PathRefusal{"SweepPlotIsTheReplot", "qrl-sweep", {"--replot", "old.csv", "--plot", "./old.csv"},
                    "--plot = './old.csv' is the input --replot 'old.csv'"},
        PathRefusal{"SweepEmptyPlot", "qrl-sweep", sweep({"--plot", ""}), "--plot is empty"},
        PathRefusal{"ConvergencePngIsTheCsv", "qrl-convergence", {"--from-csv", "old.csv", "--png", "old.csv"},
                    "--png = 'old.csv' is the input --from-csv 'old.csv'"},
        PathRefusal{"ConvergenceCsvAndPngTheSame", "qrl-convergence", {"--cells", "3", "--csv", "old.csv", "--png", "./old.csv"},
                    "--png = './old.csv' is the same file as --csv 'old.csv'"},
        PathRefusal{"ConvergenceEmptyCsv", "qrl-convergence", {"--cells", "3", "--csv", ""}, "--csv is empty"},
        PathRefusal{"CalibrateJsonLooksLikeAnOption", "qrl-calibrate", {"--nu", "0.1", "--cells", "3", "--json", "-q"},
                    "--json = '-q' looks like an option"},
        PathRefusal{"ExtremeEmptyMarkdown", "qrl-extreme", {"--markdown", ""}, "--markdown is empty"},
        PathRefusal{"BenchCsvIsADirectory", "qrl-bench", {"--cells", "3", "--csv", "."}, "--csv = '.' is a directory"}),
    [](const ::testing::TestParamInfo<PathRefusal>& info) { return std::string(info.param.name); });

// The same checks let distinct files through: a network read and written under other names (and
// a second run with the written file as input), with both outputs new.
TEST(FilePaths, DistinctFilesAreAccepted) {
  TempDir dir;
  auto o = run_tool(small({"--write-network", "a.qrl", "-q"}), dir.path().string());
  ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  o = run_tool({"--network", "a.qrl", "--json", "./b.json", "--write-network", "b.qrl", "-q"},
               dir.path().string());
  ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  EXPECT_EQ(slurp(dir / "b.qrl"), slurp(dir / "a.qrl"));
  EXPECT_NE(slurp(dir / "b.json").find("\"realizations\""), std::string::npos);
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"a.qrl", "b.json", "b.qrl"}));
}

// A FIFO or device as output is written in place (never replaced by a regular file), and a write
// error names the file, the system's reason and the outputs already written. The FIFO comes
// first: only a tool that writes it in place is given /dev/full of the system.
TEST(FilePaths, AFifoIsWrittenInPlaceAndAWriteErrorSaysWhatWasWritten) {
  TempDir dir;
  const std::string fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Held open for reading and writing, so that the tool's open does not wait for a reader; the
  // JSON of one N = 3 realization (a few kB) fits the pipe's buffer.
  const int fd = ::open(fifo.c_str(), O_RDWR | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  auto o = run_tool(small({"--json", "pipe", "-q"}), dir.path().string());
  std::string piped;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fd, buffer, sizeof buffer)) > 0;) piped.append(buffer, static_cast<size_t>(n));
  ::close(fd);
  ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  ASSERT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
  EXPECT_NE(piped.find("\"realizations\""), std::string::npos) << piped;

  if (::stat("/dev/full", &st) != 0 || !S_ISCHR(st.st_mode)) GTEST_SKIP() << "no /dev/full here";
  o = run_tool(small({"--json", "a.json", "--write-network", "/dev/full", "-q"}), dir.path().string());
  EXPECT_TRUE(o.exited && o.exit_code == 1) << o.describe();
  EXPECT_NE(o.err.find("cannot write '/dev/full': " + std::string(std::strerror(ENOSPC)) +
                       " (already written: a.json)"),
            std::string::npos)
      << o.err;
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_NE(slurp(dir / "a.json").find("\"realizations\""), std::string::npos);
}

}  // namespace

namespace {

// The libFuzzer target of the option parsing runs the tool's option table
// (qrl::internal::StiffnessCommandLine, tests/fuzz/cli_options_check.hpp). When this fails, the
// tool declares an option outside that table: declare it in app/stiffness_options.cpp instead.
TEST(OptionTable, TheFuzzedTableHasTheOptionsOfTheTool) {
  const auto o = qrl_cli_test::run_tool({"--help"});
  ASSERT_TRUE(o.exited && o.exit_code == 0) << o.describe();
  std::set<std::string> tool;
  std::istringstream help(o.out);
  for (std::string line; std::getline(help, line);) {
    std::istringstream words(line);
    std::string first;
    if (!(words >> first) || first.rfind("-", 0) != 0) continue;
    std::istringstream names(first);
    for (std::string name; std::getline(names, name, ',');)
      if (name.rfind("--", 0) == 0) tool.insert(name);
  }
  qrl::internal::StiffnessCommandLine copy;
  std::set<std::string> fuzzed;
  for (const CLI::Option* option : copy.app.get_options())
    for (const auto& name : option->get_lnames()) fuzzed.insert("--" + name);
  EXPECT_EQ(tool, fuzzed) << "qrl-stiffness --help:\n" << o.out;
}

}  // namespace
