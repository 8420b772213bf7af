// The bookkeeping of the convergence study (studies/convergence_study.hpp) on hand-made
// checkpoints and rows: a dynamic call's history splits into its runs, an estimate cut at a step
// sums the runs' times and averages the ±ε columns, and the times to a threshold read the rows
// as the study defines them.
#include "studies/convergence_study.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using qrl::DynamicCheckpoint;
using qrl::internal::ConvergenceRow;
using qrl::internal::DynamicRunHistory;

DynamicCheckpoint checkpoint(int voigt, double strain, long step, double wall, double column) {
  DynamicCheckpoint c;
  c.voigt = voigt;
  c.strain = strain;
  c.step = step;
  c.wall_seconds = wall;
  c.column = qrl::Vector6d::Constant(column);
  return c;
}

TEST(ConvergenceStudy, HistorySplitsIntoRunsStartingWhereThePreviousEnded) {
  const std::vector<DynamicCheckpoint> history = {
      checkpoint(0, 1e-4, 0, 0.1, 1), checkpoint(0, 1e-4, 100, 0.2, 2),
      checkpoint(0, -1e-4, 0, 0.3, 3), checkpoint(0, -1e-4, 100, 0.4, 4),
      checkpoint(0, -1e-4, 200, 0.5, 5), checkpoint(5, 1e-4, 0, 0.6, 6)};
  const std::vector<double> cpu = {0.01, 0.02, 0.03, 0.04, 0.05, 0.06};
  const auto runs = qrl::internal::split_runs(history, cpu);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].points.size(), 2u);
  EXPECT_EQ(runs[0].start_wall, 0.0);
  EXPECT_EQ(runs[1].strain, -1e-4);
  EXPECT_EQ(runs[1].points.size(), 3u);
  EXPECT_EQ(runs[1].start_wall, 0.2);
  EXPECT_EQ(runs[1].start_cpu, 0.02);
  EXPECT_EQ(runs[2].voigt, 5);
  EXPECT_EQ(runs[2].start_wall, 0.5);
}

TEST(ConvergenceStudy, DynamicSeriesCutsEveryRunAtTheStepAndSumsTheirTimes) {
  DynamicRunHistory plus, minus, shear;
  plus.points = {checkpoint(0, 1e-4, 0, 1.0, 10), checkpoint(0, 1e-4, 100, 2.0, 8)};
  plus.cpu = {0.5, 1.5};
  minus.start_wall = 2.0;
  minus.start_cpu = 1.5;
  minus.points = {checkpoint(0, -1e-4, 0, 3.0, 6), checkpoint(0, -1e-4, 100, 4.0, 4),
                  checkpoint(0, -1e-4, 200, 5.0, 2)};
  minus.cpu = {2.5, 3.5, 4.5};
  shear.start_wall = 5.0;
  shear.start_cpu = 4.5;
  shear.points = {checkpoint(5, 1e-4, 0, 5.5, 3)};
  shear.cpu = {5.0};
  const auto series = qrl::internal::dynamic_series({&plus, &minus}, {&shear});
  ASSERT_EQ(series.size(), 3u);  // steps 0, 100, 200
  EXPECT_EQ(series[2].step, 200);
  // At 200 the +ε run is at its stop (step 100): its whole time 2 s, the −ε run's 3 s, shear 0.5 s.
  EXPECT_DOUBLE_EQ(series[2].wall, 2.0 + 3.0 + 0.5);
  EXPECT_DOUBLE_EQ(series[2].cpu, 1.5 + 3.0 + 0.5);
  // The mean of the ±ε columns: (8 + 2)/2; C12 is the mean of components 1 and 2 of it.
  EXPECT_DOUBLE_EQ(series[2].C.C11, 5.0);
  EXPECT_DOUBLE_EQ(series[2].C.C12, 5.0);
  EXPECT_DOUBLE_EQ(series[2].C.C44, 3.0);
  EXPECT_TRUE(series[2].all_stopped);
  EXPECT_FALSE(series[1].all_stopped);
  EXPECT_DOUBLE_EQ(series[1].C.C11, (8.0 + 4.0) / 2);
}

ConvergenceRow row(double wall, double max_err) {
  ConvergenceRow r;
  r.wall = wall;
  r.cpu = 2 * wall;
  r.max_err = max_err;
  return r;
}

TEST(ConvergenceStudy, TimeToStayBelowIsAfterTheLastExcursion) {
  const std::vector<ConvergenceRow> rows = {row(1, 1e-3), row(2, 1e-7), row(3, 1e-5), row(4, 1e-7),
                                            row(5, 1e-8)};
  std::vector<const ConvergenceRow*> series;
  for (const auto& r : rows) series.push_back(&r);
  EXPECT_EQ(qrl::internal::time_to_stay_below(series, 1e-6, false), 4.0);
  EXPECT_EQ(qrl::internal::time_to_stay_below(series, 1e-6, true), 8.0);
  EXPECT_TRUE(std::isnan(qrl::internal::time_to_stay_below(series, 1e-9, false)));
  // The fastest single row at the threshold is the earlier one that left it again.
  EXPECT_EQ(qrl::internal::fastest_below(series, 1e-6, false), 2.0);
  EXPECT_TRUE(std::isnan(qrl::internal::fastest_below(series, 1e-9, false)));
}

TEST(ConvergenceStudy, AnUnmeasuredConstantLeavesNoMaximumError) {
  ConvergenceRow r;
  r.C = {2.0, 1.0, std::nan("")};
  qrl::internal::compare_with_reference(r, {1.0, 1.0, 1.0});
  EXPECT_DOUBLE_EQ(r.err11, 1.0);
  EXPECT_DOUBLE_EQ(r.err12, 0.0);
  EXPECT_TRUE(std::isnan(r.max_err));
}

}  // namespace
