// The paper's load cases (--method dynamic|nonlinear, --load-cases paper) and static
// --components cubic measure only part of C (issue 12 §2): the JSON must give null for every
// entry and derived quantity not measured, keep the measured entries as measured, and report
// C11 = C_11, C12 = (C_21 + C_31)/2, C44 = C_66 (qrl::PaperConstants), which must agree with the
// same definition applied to the full static C of the same lattice.
//
// Tolerances (against the full static C from CHOLMOD, whose own error is its error_estimate):
//   nonlinear  central differences: (5·ε² + residual force)·max|C|, as tests/stiffness/nonlinear_test
//   dynamic    one-sided: 3·ε·max|C|, as tests/stiffness/dynamic_test (bound 2 there)
//   cubic, CG  the promise 100·tol² relative to the scale of its solved strains, max_j s_jᵀCs_j,
//              at most 4·max|C| (s = e_1, e_2 + e_3, e_6: |s|² ≤ 2, and each entry of the 2×2
//              block of C is ≤ max|C|), plus the reference's error_estimate·max|C|.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/tool.hpp"

namespace {

using qrl_cli_test::run_tool;
using qrl_cli_test::slurp;
using qrl_cli_test::TempDir;

// N = 3 (108 particles), one realization: a second or less per method.
const std::vector<std::string> kLattice = {"--cells", "3", "--realizations", "1", "-q"};

nlohmann::json run_json(std::vector<std::string> args) {
  TempDir dir;
  args.insert(args.end(), kLattice.begin(), kLattice.end());
  args.insert(args.end(), {"--json", dir / "out.json"});
  const auto outcome = run_tool(args);
  EXPECT_TRUE(outcome.exited && outcome.exit_code == 0) << outcome.describe();
  EXPECT_NE(outcome.out.find("C11 = C_11, C12 = (C_21 + C_31)/2, C44 = C_66"), std::string::npos)
      << "the table says what C11, C12, C44 are\n" << outcome.out;
  return nlohmann::json::parse(slurp(dir.path() / "out.json"));
}

struct Full {
  double C[6][6];
  double scale = 0;  // max|C_ij|
  double error_estimate = 0;
  double C11() const { return C[0][0]; }
  double C12() const { return 0.5 * (C[1][0] + C[2][0]); }
  double C44() const { return C[5][5]; }
};

// The full static C by CHOLMOD (the reference).
Full full_static() {
  TempDir dir;
  std::vector<std::string> args = {"--solver", "cholmod", "--json", dir / "out.json"};
  args.insert(args.end(), kLattice.begin(), kLattice.end());
  const auto outcome = run_tool(args);
  EXPECT_TRUE(outcome.exited && outcome.exit_code == 0) << outcome.describe();
  const auto j = nlohmann::json::parse(slurp(dir.path() / "out.json"));
  Full f;
  const auto& r = j["realizations"][0];
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k) {
      f.C[i][k] = r["stiffness"][i][k].get<double>();
      f.scale = std::max(f.scale, std::abs(f.C[i][k]));
    }
  f.error_estimate = r["diagnostics"]["error_estimate"].get<double>();
  EXPECT_NE(j["constants"].get<std::string>().find("cubic averages"), std::string::npos);
  EXPECT_TRUE(r["A_U"].is_number());
  return f;
}

// Every moduli key that needs the full C is null, in each realization and in mean/std/sem.
void expect_averages_null(const nlohmann::json& j) {
  for (const char* key : {"K_V", "G_V", "K_R", "G_R", "K_H", "G_H", "E_H", "nu_H", "A_U"}) {
    EXPECT_TRUE(j["realizations"][0][key].is_null()) << key;
    for (const char* stat : {"mean", "std", "sem"}) EXPECT_TRUE(j[stat][key].is_null()) << stat << " " << key;
  }
  for (const char* key : {"C11", "C12", "C44", "eta", "E", "nu"}) {
    EXPECT_TRUE(j["realizations"][0][key].is_number()) << key;
    EXPECT_TRUE(j["mean"][key].is_number()) << key;
  }
  EXPECT_TRUE(j["realizations"][0]["diagnostics"]["min_eigenvalue_C"].is_null());
  EXPECT_NE(j["constants"].get<std::string>().find("C11 = C_11, C12 = (C_21 + C_31)/2, C44 = C_66"),
            std::string::npos);
}

void expect_constants(const nlohmann::json& r, const Full& full, double tol) {
  EXPECT_NEAR(r["C11"].get<double>(), full.C11(), tol);
  EXPECT_NEAR(r["C12"].get<double>(), full.C12(), tol);
  EXPECT_NEAR(r["C44"].get<double>(), full.C44(), tol);
}

class PaperLoadCases : public ::testing::TestWithParam<const char*> {};

TEST_P(PaperLoadCases, UnappliedColumnsAreNullAndConstantsArePapers) {
  const std::string method = GetParam();
  const Full full = full_static();
  const auto j = run_json({"--method", method});
  const auto& r = j["realizations"][0];
  const double strain = j["parameters"]["strain"].get<double>();
  // Columns ε_11 (0) and ε_12 (5) are applied: all six entries of each are measured, the
  // couplings (C_41, C_51, C_61, C_16, …) included; the other four columns are null, in each
  // realization and in the mean.
  for (const char* key : {"stiffness", "stiffness_mean"}) {
    const auto& C = std::string(key) == "stiffness" ? r[key] : j[key];
    for (int i = 0; i < 6; ++i)
      for (int k = 0; k < 6; ++k) {
        if (k == 0 || k == 5)
          EXPECT_TRUE(C[i][k].is_number()) << key << " (" << i << ", " << k << ")";
        else
          EXPECT_TRUE(C[i][k].is_null()) << key << " (" << i << ", " << k << ")";
      }
  }
  expect_averages_null(j);
  const double tol = method == "nonlinear"
                         ? (5 * strain * strain + r["diagnostics"]["residual"].get<double>()) * full.scale
                         : 3 * strain * full.scale;
  expect_constants(r, full, tol);
  // A measured coupling is kept as measured (not zeroed): C_61 of a random lattice is not 0.
  EXPECT_NEAR(r["stiffness"][5][0].get<double>(), full.C[5][0], tol);
  EXPECT_GT(std::abs(full.C[5][0]), 10 * tol) << "the lattice has a measurable C_61";
}

INSTANTIATE_TEST_SUITE_P(Methods, PaperLoadCases, ::testing::Values("dynamic", "nonlinear"));

TEST(StaticCubic, OnlyThePapersConstantsAreReported) {
  const Full full = full_static();
  const auto j = run_json({"--components", "cubic", "--solver", "cg"});
  const auto& r = j["realizations"][0];
  // Measured as entries: C_11 and C_66 only (C_21 and C_31 are solved as their sum: C12).
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k) {
      const bool measured = (i == 0 && k == 0) || (i == 5 && k == 5);
      EXPECT_EQ(r["stiffness"][i][k].is_number(), measured) << "(" << i << ", " << k << ")";
    }
  expect_averages_null(j);
  const double cg_tol = j["parameters"]["cg_tol"].get<double>();
  ASSERT_EQ(cg_tol, 1e-6) << "the default tolerance";
  const double tol = (100 * cg_tol * cg_tol * 4 + full.error_estimate) * full.scale;
  expect_constants(r, full, tol);
  EXPECT_EQ(r["stiffness"][0][0].get<double>(), r["C11"].get<double>());
  EXPECT_EQ(r["stiffness"][5][5].get<double>(), r["C44"].get<double>());
}

// A sweep with --components cubic has no A^U: its CSV says nan and a plot of it is refused (exit 2,
// naming why), up front when computing and on --replot, instead of a gnuplot error.
TEST(SweepCubic, AnisotropyIndexIsMissingNotPlotted) {
  TempDir dir;
  const std::string sweep = qrl_cli_test::tool_path("qrl-sweep");
  const std::vector<std::string> common = {"--param", "kdev", "--values", "0.67", "--cells", "3",
                                           "--realizations", "1", "--components", "cubic", "-q"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), common.begin(), common.end());
    return extra;
  };
  const auto refused = run_tool(with({"--plot-y", "A_U", "--plot", dir / "a.png"}), "", {},
                                std::chrono::seconds(60), sweep);
  EXPECT_TRUE(refused.exited && refused.exit_code == 2) << refused.describe();
  EXPECT_NE(refused.err.find("A_U needs the full C"), std::string::npos) << refused.err;

  const auto computed = run_tool(with({"--csv", dir / "s.csv"}), "", {}, std::chrono::seconds(60), sweep);
  ASSERT_TRUE(computed.exited && computed.exit_code == 0) << computed.describe();
  EXPECT_NE(slurp(dir.path() / "s.csv").find(",nan,nan,"), std::string::npos) << "A_U_mean, A_U_sem";
  const auto replot = run_tool({"--replot", dir / "s.csv", "--plot-y2", "A_U", "--plot", dir / "b.png", "-q"},
                               "", {}, std::chrono::seconds(60), sweep);
  EXPECT_TRUE(replot.exited && replot.exit_code == 2) << replot.describe();
  EXPECT_NE(replot.err.find("A_U needs the full C"), std::string::npos) << replot.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "a.png"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "b.png"));
}

}  // namespace
