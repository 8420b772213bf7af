// The interrupt checks (qrl/error.hpp): every long computation polls its check and stops with
// qrl::Interrupted when it says so, an ensemble keeps the type through its workers, and a check
// that never fires changes no bit of the result.
#include <gtest/gtest.h>

#include <atomic>
#include <string>

#include "qrl/cross_checks.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "support/lattices.hpp"

namespace {

// A check that asks to stop at its `stop_at`-th call (1-based), counting every call.
struct CountingCheck {
  explicit CountingCheck(long stop_at) : stop_at(stop_at) {}
  long stop_at;
  std::atomic<long> calls{0};
  qrl::InterruptCheck check() {
    return [this] { return ++calls >= stop_at; };
  }
};

template <class Call>
std::string interrupted_message(Call call) {
  try {
    call();
  } catch (const qrl::Interrupted& e) {
    return e.what();
  }
  ADD_FAILURE() << "not interrupted";
  return "";
}

TEST(InterruptCheck, StopsConjugateGradientsBetweenIterations) {
  // N = 8: 6141 unknowns, above cg_min_unknowns, so `auto` runs CG (tens of iterations).
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(8), 0);
  CountingCheck never(1L << 60);
  qrl::StaticOptions options;
  options.interrupt = never.check();
  const qrl::StiffnessResult checked = qrl::static_stiffness(network, options);
  ASSERT_EQ(checked.diagnostics.solver, "cg");
  const long polls = never.calls;
  EXPECT_GT(polls, checked.diagnostics.iterations / 6);  // at least once per block iteration

  options.interrupt = nullptr;
  const qrl::StiffnessResult plain = qrl::static_stiffness(network, options);
  EXPECT_TRUE(plain.C == checked.C);  // the check changes nothing

  CountingCheck halfway(polls / 2);
  options.interrupt = halfway.check();
  const std::string message = interrupted_message([&] { qrl::static_stiffness(network, options); });
  EXPECT_NE(message.find("conjugate gradients: interrupted"), std::string::npos) << message;
  EXPECT_EQ(halfway.calls, polls / 2);  // stopped at once, no poll after the one that fired
}

TEST(InterruptCheck, StopsTheStaticPathBeforeAnyWork) {
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(3), 0);
  CountingCheck first(1);
  qrl::StaticOptions options;
  options.solver = qrl::LinearSolver::cholmod;
  options.interrupt = first.check();
  const std::string message = interrupted_message([&] { qrl::static_stiffness(network, options); });
  EXPECT_NE(message.find("static stiffness: interrupted"), std::string::npos) << message;
  EXPECT_EQ(first.calls, 1);
}

TEST(InterruptCheck, StopsDynamicRelaxationAtAStep) {
  const qrl::QrlParameters p = qrl::test::lattice(3);
  const qrl::Network network = qrl::make_quasi_random_network(p, 0);
  qrl::DynamicOptions options = qrl::test::paper_dynamic_options(p);
  CountingCheck at(500);
  options.interrupt = at.check();
  const std::string message = interrupted_message([&] { qrl::dynamic_stiffness(network, options); });
  EXPECT_NE(message.find("dynamic relaxation: interrupted"), std::string::npos) << message;
  EXPECT_EQ(at.calls, 500);
}

TEST(InterruptCheck, StopsNonlinearMinimisationInBothFormulations) {
  const qrl::Network network = qrl::make_quasi_random_network(qrl::test::lattice(3), 0);
  for (const auto formulation :
       {qrl::NonlinearFormulation::least_squares, qrl::NonlinearFormulation::gradient_lbfgs}) {
    qrl::NonlinearOptions options;
    options.formulation = formulation;
    CountingCheck at(3);
    options.interrupt = at.check();
    const std::string message = interrupted_message([&] { qrl::nonlinear_stiffness(network, options); });
    EXPECT_NE(message.find("nonlinear minimisation"), std::string::npos) << message;
    EXPECT_EQ(at.calls, 3);
  }
}

TEST(InterruptCheck, KeepsItsTypeThroughEnsembleWorkers) {
  qrl::EnsembleOptions options;
  options.lattice = qrl::test::lattice(3);
  options.realizations = 4;
  options.threads = 2;
  CountingCheck first(1);
  options.solver.interrupt = first.check();
  const std::string message = interrupted_message([&] { qrl::run_ensemble(options); });
  EXPECT_EQ(message.rfind("realization 0: ", 0), 0u) << message;
  // Each worker stops at its first poll once the check fires: no realization runs to its end.
  EXPECT_LE(first.calls, 2);
}

}  // namespace
