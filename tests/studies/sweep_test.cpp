#include "qrl/sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "studies/sweep_csv.hpp"
#include "qrl/error.hpp"
#include "studies/crossings.hpp"
#include "support/enum_round_trip.hpp"

namespace {

std::vector<std::string> split(const std::string& line) {
  // The message is the only quoted field and comes last.
  std::vector<std::string> out;
  std::string field;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) {
      out.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  out.push_back(field);
  return out;
}

std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) rows.push_back(split(line));
  return rows;
}

qrl::SweepOptions small_sweep(qrl::SweepParameter which, std::vector<double> values) {
  qrl::SweepOptions o;
  o.parameter = which;
  o.values = std::move(values);
  o.ensemble.lattice.cells = 4;
  o.ensemble.realizations = 2;
  return o;
}

size_t column(const std::string& name) {
  const auto& c = qrl::internal::kSweepCsvColumns;
  return static_cast<size_t>(std::find(c.begin(), c.end(), name) - c.begin());
}

TEST(SweepRange, InclusiveAndExact) {
  const auto v = qrl::sweep_range(0.0, 0.9, 0.05);
  ASSERT_EQ(v.size(), 19u);
  EXPECT_EQ(v.front(), 0.0);
  EXPECT_EQ(v[6], 0.3);  // not 0.30000000000000004
  EXPECT_EQ(v.back(), 0.9);
  const auto down = qrl::sweep_range(1.9, 1.4, -0.1);
  ASSERT_EQ(down.size(), 6u);
  EXPECT_EQ(down.back(), 1.4);
  EXPECT_EQ(qrl::sweep_range(2.0, 2.0, 0.5), std::vector<double>{2.0});
  EXPECT_THROW(qrl::sweep_range(0.0, 1.0, -0.1), qrl::InvalidInput);
  EXPECT_THROW(qrl::sweep_range(0.0, 1.0, 0.0), qrl::InvalidInput);
  EXPECT_THROW(qrl::sweep_range(0.0, NAN, 0.1), qrl::InvalidInput);
  EXPECT_THROW(qrl::sweep_range(0.0, 1.0, 1e-9), qrl::InvalidInput);  // too many values
}

TEST(SweepRange, MergeKeepsTheDirectionAndDropsDuplicates) {
  const auto up = qrl::merge_sweep_values(qrl::sweep_range(0.6, 0.8, 0.1), {0.65, 0.7, 0.62});
  EXPECT_EQ(up, (std::vector<double>{0.6, 0.62, 0.65, 0.7, 0.8}));
  const auto down = qrl::merge_sweep_values(qrl::sweep_range(1.9, 1.7, -0.1), {1.75});
  EXPECT_EQ(down, (std::vector<double>{1.9, 1.8, 1.75, 1.7}));
  EXPECT_EQ(qrl::merge_sweep_values({}, {3.0, 1.0, 2.0}), (std::vector<double>{1.0, 2.0, 3.0}));
}

TEST(Sweep, CsvColumnsCountsAndMonotoneOrder) {
  const auto result = qrl::run_sweep(small_sweep(qrl::SweepParameter::kdev, {0.0, 0.4, 0.67}));
  std::ostringstream csv;
  qrl::internal::write_sweep_csv(csv, result);
  const auto rows = rows_of(csv.str());
  ASSERT_EQ(rows.size(), 4u);  // header + one row per value
  EXPECT_EQ(rows[0], qrl::internal::kSweepCsvColumns);
  double previous = -1;
  for (size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), rows[0].size()) << csv.str();
    EXPECT_EQ(rows[r][column("parameter")], "kdev");
    EXPECT_EQ(rows[r][column("status")], "stable");
    EXPECT_EQ(rows[r][column("value")], rows[r][column("kdev")]);
    EXPECT_EQ(rows[r][column("realizations")], "2");
    const double v = std::stod(rows[r][column("value")]);
    EXPECT_GT(v, previous);
    previous = v;
    EXPECT_FALSE(rows[r][column("eta_mean")].empty());
    EXPECT_EQ(rows[r][column("angles_per_particle")], "0");
  }
  // k_dev = 0: the perfect FCC (conventions §7), no scatter, 21 bonds per particle.
  EXPECT_NEAR(std::stod(rows[1][column("eta_mean")]), 1.224295, 1e-6);
  EXPECT_NEAR(std::stod(rows[1][column("nu_mean")]), 0.275210, 1e-6);
  EXPECT_EQ(rows[1][column("eta_sem")], "0");
  EXPECT_EQ(rows[1][column("bonds_per_particle")], "21");
  // The mean over realizations is what the statistics say.
  const auto& p = result.points[2];
  ASSERT_EQ(p.realizations.size(), 2u);
  EXPECT_NEAR(p.nu.mean, 0.5 * (p.realizations[0].moduli.nu + p.realizations[1].moduli.nu), 1e-15);
  EXPECT_GT(p.nu.sem, 0);

  std::ostringstream long_csv;
  qrl::internal::write_sweep_realizations_csv(long_csv, result);
  EXPECT_EQ(rows_of(long_csv.str()).size(), 1u + 3u * 2u);

  // Read back (for --replot): the same points.
  std::istringstream in(csv.str());
  const auto back = qrl::internal::read_sweep_csv(in);
  ASSERT_EQ(back.points.size(), 3u);
  EXPECT_EQ(back.parameter, qrl::SweepParameter::kdev);
  EXPECT_EQ(back.realizations, 2);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.points[i].value, result.points[i].value);
    EXPECT_NEAR(back.points[i].eta.mean, result.points[i].eta.mean, 1e-9);
    EXPECT_NEAR(back.points[i].nu.sem, result.points[i].nu.sem, 1e-9 * (1 + result.points[i].nu.sem));
  }
}

// Text of the file is never shown raw (issue 25, item 11): the texts --replot prints come back
// escaped, and a refusal quotes the field escaped. The first point of the paper's Fig. 3 sweep,
// with ESC and BEL written into its fields.
TEST(Sweep, TextReadBackIsEscaped) {
  std::ifstream in(QRL_SOURCE_DIR "/data/fig3_eta_vs_kdev.csv");
  std::string header, row;
  ASSERT_TRUE(std::getline(in, header) && std::getline(in, row));
  auto with = [&](const std::string& from, const std::string& to) {
    std::string changed = row;
    const size_t at = changed.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return header + "\n" + changed.replace(at, from.size(), to) + "\n";
  };
  auto read = [](const std::string& csv) {
    std::istringstream text(csv);
    return qrl::internal::read_sweep_csv(text);
  };
  auto refusal = [&](const std::string& csv) {
    try {
      read(csv);
    } catch (const qrl::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no refusal");
  };
  const auto back = read(with(",none,construction,", ",none\x1b[2J,construction\x07,"));
  ASSERT_EQ(back.points.size(), 1u);
  EXPECT_EQ(back.points[0].solver, "none\\x1b[2J");
  EXPECT_EQ(back.points[0].stability, "construction\\x07");
  EXPECT_EQ(read(with(",\"\"", ",\"why\x1b]0;t\x07\"")).points[0].message, "why\\x1b]0;t\\x07");
  EXPECT_EQ(refusal(with("kdev,0,20,0,", "kdev,0,20,0\x1b[5m,")),
            "sweep CSV line 2: column kdev = '0\\x1b[5m' is not a number");
  EXPECT_EQ(refusal(with(",stable,", ",\x07stable,")),
            "sweep CSV line 2: status '\\x07stable' is not stable, unstable or failed");
  EXPECT_EQ(refusal(with("kdev,0,20,", "\x1b[2Jkdev,0,20,")),
            "sweep CSV line 2: parameter '\\x1b[2Jkdev' is not kdev, cphi0, lmin or acut");
}

TEST(Sweep, DescendingLminWithAngleSprings) {
  auto o = small_sweep(qrl::SweepParameter::lmin, qrl::sweep_range(1.9, 1.6, -0.1));
  o.ensemble.lattice.c_phi0 = 1.0;
  const auto result = qrl::run_sweep(o);
  ASSERT_EQ(result.points.size(), 4u);
  EXPECT_EQ(result.points.front().angles_per_particle.mean, 0.0);  // L_min = a_cut: none
  for (size_t i = 1; i < result.points.size(); ++i) {
    EXPECT_LT(result.points[i].value, result.points[i - 1].value);
    // A lower L_min keeps every triangle of a higher one: more angle springs, lower ν (c_φ0 > 0).
    EXPECT_GE(result.points[i].angles_per_particle.mean, result.points[i - 1].angles_per_particle.mean);
    EXPECT_LE(result.points[i].nu.mean, result.points[i - 1].nu.mean + 1e-12);
  }
}

TEST(Sweep, UnstablePointIsRecordedAndTheSweepGoesOn) {
  // Strongly negative angle springs on many triangles: the Hessian is indefinite.
  auto o = small_sweep(qrl::SweepParameter::cphi0, {0.5, -0.01, -3.0, -4.0});
  o.ensemble.lattice.L_min = 1.2;
  const auto result = qrl::run_sweep(o);
  ASSERT_EQ(result.points.size(), 4u);
  EXPECT_EQ(result.points[0].status, qrl::PointStatus::stable);
  EXPECT_EQ(result.points[1].status, qrl::PointStatus::stable);
  EXPECT_EQ(result.points[1].stability, "cholesky");  // auto proves it with a factorisation
  for (size_t i : {2u, 3u}) {
    EXPECT_EQ(result.points[i].status, qrl::PointStatus::unstable);
    EXPECT_NE(result.points[i].message.find("not positive definite"), std::string::npos)
        << result.points[i].message;
    EXPECT_GT(result.points[i].angles_per_particle.mean, 0);  // counted on realization 0
    EXPECT_EQ(result.points[i].counted_realizations, 1);
    EXPECT_TRUE(result.points[i].realizations.empty());
  }

  std::ostringstream csv;
  qrl::internal::write_sweep_csv(csv, result);
  const auto rows = rows_of(csv.str());
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[3][column("status")], "unstable");
  EXPECT_TRUE(rows[3][column("nu_mean")].empty());
  EXPECT_NE(rows[3][column("message")].find("not positive definite"), std::string::npos);
  EXPECT_EQ(rows[2][column("stability")], "cholesky");

  o.stop_on_unstable = true;
  EXPECT_EQ(qrl::run_sweep(o).points.size(), 3u);
}

TEST(Sweep, RefusesBadValuesBeforeSolving) {
  EXPECT_THROW(qrl::run_sweep(small_sweep(qrl::SweepParameter::kdev, {0.2, 0.1, 0.3})), qrl::InvalidInput);
  EXPECT_THROW(qrl::run_sweep(small_sweep(qrl::SweepParameter::kdev, {0.2, 0.2})), qrl::InvalidInput);
  EXPECT_THROW(qrl::run_sweep(small_sweep(qrl::SweepParameter::kdev, {0.5, 1.2})), qrl::InvalidInput);
  EXPECT_THROW(qrl::run_sweep(small_sweep(qrl::SweepParameter::kdev, {})), qrl::InvalidInput);
  auto o = small_sweep(qrl::SweepParameter::lmin, {1.5, 2.5});  // L_min > a_cut
  EXPECT_THROW(qrl::run_sweep(o), qrl::InvalidInput);
  EXPECT_THROW(qrl::parse_sweep_parameter("cells"), qrl::InvalidInput);
  EXPECT_EQ(qrl::parse_sweep_parameter("acut"), qrl::SweepParameter::acut);
}

// The names the CSV, the JSON and --param spell, through from_string and back; other text is refused.
TEST(Sweep, EnumNamesRoundTrip) {
  qrl::test::expect_names<qrl::SweepParameter>({{qrl::SweepParameter::kdev, "kdev"},
                                                {qrl::SweepParameter::cphi0, "cphi0"},
                                                {qrl::SweepParameter::lmin, "lmin"},
                                                {qrl::SweepParameter::acut, "acut"}},
                                               {"cells"});
  qrl::test::expect_round_trip<qrl::PointStatus>(
      {{qrl::PointStatus::stable, "stable"}, {qrl::PointStatus::unstable, "unstable"}, {qrl::PointStatus::failed, "failed"}},
      {"Stable"});
}

TEST(SweepCrossings, LinearInterpolationAndPropagatedError) {
  qrl::SweepResult r;
  for (double x : {0.0, 1.0, 2.0, 3.0}) {
    qrl::SweepPoint p;
    p.value = x;
    p.nu.mean = 0.5 - 0.2 * x;  // crosses 0 at x = 2.5
    p.nu.sem = 0.01 * (1 + x);
    r.points.push_back(p);
  }
  r.points[1].status = qrl::PointStatus::unstable;  // pairs with an unstable point are skipped
  auto c = qrl::internal::find_crossings(r, "nu", 0.0);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].x, 2.5, 1e-12);
  EXPECT_EQ(c[0].x1, 2.0);
  EXPECT_EQ(c[0].x2, 3.0);
  const double expected = std::sqrt(std::pow(0.5 * 0.03, 2) + std::pow(0.5 * 0.04, 2)) / 0.2;
  EXPECT_NEAR(c[0].sigma, expected, 1e-12);
  EXPECT_TRUE(std::isnan(c[0].per_realization_mean));  // no realization data
  EXPECT_TRUE(qrl::internal::find_crossings(r, "nu", 5.0).empty());
  EXPECT_THROW(qrl::internal::find_crossings(r, "mu", 0.0), qrl::InvalidInput);
}

}  // namespace
