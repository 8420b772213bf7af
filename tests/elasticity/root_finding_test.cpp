#include "elasticity/root_finding.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "qrl/error.hpp"

namespace {

using qrl::internal::brent_root;
using qrl::internal::RootOptions;

TEST(BrentRoot, SquareRootOfTwo) {
  int calls = 0;
  const auto f = [&](double x) {
    ++calls;
    return x * x - 2.0;
  };
  RootOptions o;
  o.x_tolerance = 1e-13;
  const auto r = brent_root(f, 0.0, 2.0, o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x, std::sqrt(2.0), 1e-12);
  EXPECT_EQ(r.evaluations, calls);
  EXPECT_LT(r.evaluations, 15);  // superlinear, not bisection's ~45
  EXPECT_LE(r.lower, r.x);
  EXPECT_GE(r.upper, r.x);
  EXPECT_LE(r.lower, std::sqrt(2.0) + 1e-12);
  EXPECT_GE(r.upper, std::sqrt(2.0) - 1e-12);
}

TEST(BrentRoot, TranscendentalAndDecreasing) {
  // cos x = x at 0.7390851332151607; f decreasing, bracket given with its values.
  const auto f = [](double x) { return std::cos(x) - x; };
  RootOptions o;
  o.x_tolerance = 1e-14;
  const auto r = brent_root(f, 0.0, 1.0, f(0.0), f(1.0), o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x, 0.7390851332151607, 1e-13);
  // The same with the ends swapped (b < a) finds the same root.
  const auto s = brent_root(f, 1.0, 0.0, f(1.0), f(0.0), o);
  EXPECT_NEAR(s.x, 0.7390851332151607, 1e-13);
}

TEST(BrentRoot, FlatFunctionAndAsymmetricBracket) {
  // (x − 1)^3 has a triple root: interpolation is poor, bisection steps must still get there.
  const auto f = [](double x) { return std::pow(x - 1.0, 3); };
  RootOptions o;
  o.x_tolerance = 1e-9;
  const auto r = brent_root(f, -10.0, 1.5, o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x, 1.0, 1e-8);
  EXPECT_LT(r.evaluations, 120);
}

TEST(BrentRoot, StepFunctionConvergesToTheJump) {
  // A Poisson ratio against L_min is a fine staircase: the root is where it jumps across zero.
  const auto f = [](double x) { return x < 0.3 ? -1.0 : 2.0; };
  RootOptions o;
  o.x_tolerance = 1e-10;
  const auto r = brent_root(f, 0.0, 1.0, o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x, 0.3, 1e-9);
  EXPECT_LE(r.upper - r.lower, 3e-10);
}

TEST(BrentRoot, FunctionToleranceStopsEarly) {
  int calls = 0;
  const auto f = [&](double x) {
    ++calls;
    return std::tanh(x - 0.25);
  };
  RootOptions o;
  o.x_tolerance = 0;
  o.f_tolerance = 1e-3;
  const auto r = brent_root(f, -1.0, 2.0, o);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(std::abs(r.f), 1e-3);
  EXPECT_NEAR(r.x, 0.25, 2e-3);
  EXPECT_LT(calls, 10);
}

TEST(BrentRoot, RootAtAnEnd) {
  const auto f = [](double x) { return x - 3.0; };
  const auto r = brent_root(f, 3.0, 5.0, f(3.0), f(5.0));
  EXPECT_EQ(r.x, 3.0);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_TRUE(r.converged);
}

TEST(BrentRoot, RefusesAMissingBracket) {
  const auto f = [](double x) { return x * x + 1.0; };
  EXPECT_THROW(brent_root(f, -1.0, 1.0), qrl::InvalidInput);
  EXPECT_THROW(brent_root(f, 0.0, 1.0, NAN, 1.0), qrl::InvalidInput);
}

TEST(BrentRoot, NonFiniteInsideIsASolverFailure) {
  const auto f = [](double x) { return x > 0.4 && x < 0.6 ? NAN : x - 0.5; };
  EXPECT_THROW(brent_root(f, 0.0, 1.0), qrl::SolverFailure);
}

TEST(BrentRoot, EvaluationLimit) {
  const auto f = [](double x) { return std::pow(x - 1.0 / 3.0, 3); };
  RootOptions o;
  o.x_tolerance = 0;
  o.max_evaluations = 5;
  const auto r = brent_root(f, 0.0, 1.0, f(0.0), f(1.0), o);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.evaluations, 5);
  EXPECT_LE(r.lower, 1.0 / 3.0);
  EXPECT_GE(r.upper, 1.0 / 3.0);
}

TEST(GoldenMinimum, ParabolaAndShallowMinimum) {
  const auto r = qrl::internal::golden_minimum([](double x) { return (x - 0.3) * (x - 0.3) + 1.0; },
                                               0.0, 1.0, 1e-6);
  EXPECT_NEAR(r.x, 0.3, 1e-6);
  EXPECT_NEAR(r.f, 1.0, 1e-12);
  EXPECT_LT(r.evaluations, 40);
  // η(k_dev) near isotropy: a shallow minimum, 1 + 0.5·(k − 0.69)², found with a coarse tolerance.
  const auto s = qrl::internal::golden_minimum(
      [](double k) { return 1.0 + 0.5 * (k - 0.69) * (k - 0.69); }, 0.8, 0.5, 0.01);
  EXPECT_NEAR(s.x, 0.69, 0.01);
  EXPECT_LT(s.evaluations, 12);
  EXPECT_THROW(qrl::internal::golden_minimum([](double x) { return x; }, 0.0, 1.0, 0.0), qrl::InvalidInput);
}

}  // namespace
