// StaticOptions: the names of its enums read back as written, unknown names are refused, and an
// invalid option is refused before any work with the option, its value and the allowed range.
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <utility>

#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "support/enum_round_trip.hpp"

namespace {

using qrl::test::expect_names;
using qrl::test::expect_round_trip;

// The names are those of the command line (--solver, --components) and of the tools' lists.
TEST(StaticOptions, EnumNamesRoundTrip) {
  expect_names<qrl::Components>({{qrl::Components::all, "all"}, {qrl::Components::cubic, "cubic"}});
  expect_names<qrl::LinearSolver>({{qrl::LinearSolver::automatic, "auto"},
                                   {qrl::LinearSolver::cholmod, "cholmod"},
                                   {qrl::LinearSolver::cg, "cg"},
                                   {qrl::LinearSolver::petsc, "petsc"}});
  expect_names<qrl::CgPreconditioner>({{qrl::CgPreconditioner::two_level, "two-level"},
                                       {qrl::CgPreconditioner::block_jacobi, "block-jacobi"},
                                       {qrl::CgPreconditioner::jacobi, "jacobi"}});
  expect_names<qrl::Ordering>({{qrl::Ordering::metis, "metis"}, {qrl::Ordering::amd, "amd"}});
}

// The stability certificates as the JSON spells them; a cross-check, which examines none, writes "".
TEST(StaticOptions, StabilityNamesRoundTrip) {
  expect_round_trip<qrl::Stability>({{qrl::Stability::cholesky, "cholesky"},
                                     {qrl::Stability::construction, "construction"},
                                     {qrl::Stability::cg_curvature, "cg-curvature"},
                                     {qrl::Stability::not_examined, ""}},
                                    {"cg_curvature"});
  EXPECT_EQ(qrl::StiffnessDiagnostics().stability, qrl::Stability::not_examined);
}

TEST(StaticOptions, InvalidOptionsAreRefusedBeforeAnyWork) {
  EXPECT_TRUE(qrl::StaticOptions{}.is_valid());
  qrl::QrlParameters p;
  p.cells = 3;
  const qrl::Network net = qrl::make_quasi_random_network(p, 0);
  for (double tol : {0.0, 1.0, -1e-3, std::numeric_limits<double>::quiet_NaN()}) {
    qrl::StaticOptions o;
    o.cg_tolerance = tol;
    std::string why;
    EXPECT_FALSE(o.is_valid(&why));
    EXPECT_NE(why.find("cg_tolerance"), std::string::npos) << why;
    EXPECT_NE(why.find("0 < cg_tolerance < 1"), std::string::npos) << why;
    EXPECT_THROW(qrl::static_stiffness(net, o), qrl::InvalidInput);
  }
  qrl::StaticOptions o;
  o.cg_max_iterations = 0;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("cg_max_iterations = 0"), std::string::npos) << why;
}

}  // namespace
