// The distributed solver (issue 17) against the serial one, run by ctest on 1, 2 and 3 ranks
// (label mpi): the ranks' springs are the serial network's, C agrees to 1e-10, every rank returns
// the same result, and the error estimate keeps the promise. Its own main() starts MPI, so this is
// not one of the globbed *_test.cpp executables.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include "parallel/ranks.hpp"
#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"
#include "stiffness/distributed_stiffness.hpp"
#include "stiffness/lattice_partition.hpp"
#include "support/lattices.hpp"

namespace {

using qrl::internal::all_gather;
using qrl::internal::distributed_static_stiffness;

// The serial network with its angle springs in the gather's order (vertex, arm1, arm2); its bonds
// are already sorted by (i, j).
qrl::Network serial_sorted(const qrl::QrlParameters& p, int realization) {
  const qrl::Network serial = qrl::make_quasi_random_network(p, realization);
  std::vector<qrl::AngleSpring> angles = serial.angles();
  std::sort(angles.begin(), angles.end(), [](const qrl::AngleSpring& a, const qrl::AngleSpring& b) {
    return std::make_tuple(a.vertex, a.arm1, a.arm2) < std::make_tuple(b.vertex, b.arm1, b.arm2);
  });
  qrl::Network sorted(serial.box());
  for (const Eigen::Vector3d& x : serial.positions()) sorted.add_particle(x);
  for (const qrl::Bond& b : serial.bonds()) sorted.add_bond(b.i, b.j, b.rest_length, b.stiffness);
  for (const qrl::AngleSpring& a : angles)
    sorted.add_angle(a.vertex, a.arm1, a.arm2, a.rest_angle, a.stiffness);
  return sorted;
}

// Collective: whether every rank holds the same bits of C and of the error estimate as rank 0.
bool same_on_every_rank(const qrl::StiffnessResult& r) {
  std::string mine(reinterpret_cast<const char*>(r.C.data()), sizeof(double) * 36);
  mine.append(reinterpret_cast<const char*>(&r.diagnostics.error_estimate), sizeof(double));
  const std::vector<std::string> all = all_gather(mine);
  return std::all_of(all.begin(), all.end(), [&](const std::string& s) { return s == all.front(); });
}

struct SpringCase {
  const char* name;
  double cphi0, lmin;
};

class DistributedSprings : public ::testing::TestWithParam<SpringCase> {};

TEST_P(DistributedSprings, AreTheSerialNetworksSprings) {
  const SpringCase c = GetParam();
  const qrl::QrlParameters p = qrl::test::lattice(8, 0.67, c.cphi0, c.lmin);
  const qrl::Network gathered = qrl::internal::gather_distributed_network(p, 1);
  if (qrl::internal::this_rank() != 0) return;
  const qrl::Network serial = serial_sorted(p, 1);
  EXPECT_EQ(gathered.bonds().size(), serial.bonds().size());
  EXPECT_EQ(gathered.angles().size(), serial.angles().size());
  if (c.cphi0 != 0) {
    EXPECT_GT(serial.angles().size(), 0u);
  }
  // Same pairs, rest values and stiffnesses bit for bit (operator== compares every field), so the
  // image shifts that make_spring_system derives from them are the same too.
  EXPECT_TRUE(gathered == serial);
}

INSTANTIATE_TEST_SUITE_P(Lattices, DistributedSprings,
                         ::testing::Values(SpringCase{"bonds", 0.0, 1.7}, SpringCase{"angles", 1.0, 1.7}),
                         [](const auto& info) { return std::string(info.param.name); });

struct StiffnessCase {
  const char* name;
  int cells;
  double cphi0, lmin;
};

class DistributedStiffness : public ::testing::TestWithParam<StiffnessCase> {};

TEST_P(DistributedStiffness, MatchesTheSerialSolver) {
  const StiffnessCase c = GetParam();
  const qrl::QrlParameters p = qrl::test::lattice(c.cells, 0.67, c.cphi0, c.lmin);
  const qrl::StaticOptions options;
  const qrl::StiffnessResult serial = qrl::static_stiffness(qrl::make_quasi_random_network(p, 0), options);
  const qrl::StiffnessResult r = distributed_static_stiffness(p, 0, options);
  // Both promise 1e-10 relative (100·cg_tolerance² at the default 1e-6) and measure ~1e-11 and
  // below; their difference is within the two errors.
  EXPECT_LT(qrl::relative_difference(r.C, serial.C), 1e-10);
  EXPECT_TRUE(same_on_every_rank(r));
  EXPECT_LE(r.diagnostics.error_estimate, qrl::promised_relative_error(options));
  EXPECT_LE(r.diagnostics.solver_error, qrl::promised_relative_error(options));
  EXPECT_GT(r.diagnostics.rounding_error, 0.0);
  EXPECT_EQ(r.diagnostics.solver, "petsc");
  EXPECT_EQ(r.diagnostics.stability, c.cphi0 < 0 ? qrl::Stability::cg_curvature : qrl::Stability::construction);
  EXPECT_TRUE(r.diagnostics.relaxed);
  EXPECT_GT(r.diagnostics.iterations, 0);
  EXPECT_EQ(r.diagnostics.hessian_nonzeros, serial.diagnostics.hessian_nonzeros);
  EXPECT_NEAR(r.diagnostics.xi_norm, serial.diagnostics.xi_norm, 1e-12 * serial.diagnostics.xi_norm);
  EXPECT_TRUE(r.complete);
  EXPECT_NEAR(r.paper.C11, serial.paper.C11, 1e-10 * serial.paper.C11);
}

INSTANTIATE_TEST_SUITE_P(Lattices, DistributedStiffness,
                         ::testing::Values(StiffnessCase{"N8_bonds", 8, 0.0, 1.7},
                                           StiffnessCase{"N8_angles", 8, 1.0, 1.7},
                                           StiffnessCase{"N8_negative_angles", 8, -0.11, 1.5},
                                           StiffnessCase{"N10_bonds", 10, 0.0, 1.7},
                                           StiffnessCase{"N10_angles", 10, 1.0, 1.7}),
                         [](const auto& info) { return std::string(info.param.name); });

// Issue 25, item 4: at a loose tolerance the strain columns stop after a few CG steps; the
// estimate (rᵀM⁻¹r over the probe's smallest Ritz value) stays above the actual error because the
// probe is solved to kProbeTolerance whatever the tolerance (before: PETSc at cg_tolerance 0.9,
// N = 4, stated below its error). The exact C is CHOLMOD's, whose own error (~1e-15) is far below
// the errors compared here (~1e-3 … 1e-6).
TEST(DistributedStiffnessEvidence, EstimateIsAboveTheErrorAtLooseTolerances) {
  for (int cells : {4, 6}) {
    const qrl::QrlParameters p = qrl::test::lattice(cells, 0.67);
    qrl::StaticOptions exact_options;
    exact_options.solver = qrl::LinearSolver::cholmod;
    const qrl::Matrix6d exact = qrl::static_stiffness(qrl::make_quasi_random_network(p, 0), exact_options).C;
    for (double tolerance : {0.9, 0.5, 0.1, 0.01}) {
      qrl::StaticOptions options;
      options.cg_tolerance = tolerance;
      const qrl::StiffnessResult r = distributed_static_stiffness(p, 0, options);
      EXPECT_GE(r.diagnostics.error_estimate, qrl::relative_difference(r.C, exact))
          << "N = " << cells << ", cg_tolerance " << tolerance;
    }
  }
}

TEST(DistributedStiffnessBorn, PerfectFccNeedsNoSolve) {
  const qrl::QrlParameters p = qrl::test::lattice(5, 0.0);
  const qrl::StiffnessResult serial = qrl::static_stiffness(qrl::make_quasi_random_network(p, 0));
  const qrl::StiffnessResult r = distributed_static_stiffness(p, 0, {});
  EXPECT_LT(qrl::relative_difference(r.C, serial.C), 1e-12);
  EXPECT_FALSE(r.diagnostics.relaxed);
  EXPECT_EQ(r.diagnostics.solver, "none");
  EXPECT_TRUE(same_on_every_rank(r));
}

TEST(DistributedStiffnessOptions, CubicComponentsAreRefused) {
  qrl::StaticOptions options;
  options.components = qrl::Components::cubic;
  EXPECT_THROW(distributed_static_stiffness(qrl::test::lattice(5), 0, options), qrl::InvalidInput);
}

TEST(DistributedStiffnessOptions, InvalidToleranceIsRefused) {
  qrl::StaticOptions options;
  options.cg_tolerance = 2.0;
  EXPECT_THROW(distributed_static_stiffness(qrl::test::lattice(5), 0, options), qrl::InvalidInput);
}

TEST(DistributedStiffnessStability, FloppyLatticeIsRefusedOnEveryRank) {
  // A cutoff below the nearest distance d_min = 1 − k_dev leaves the sites without bonds.
  qrl::QrlParameters p = qrl::test::lattice(5);
  p.a_cut = 0.3;
  p.L_min = 0.3;
  EXPECT_THROW(distributed_static_stiffness(p, 0, {}), qrl::UnstableLattice);
}

}  // namespace

int main(int argc, char** argv) {
  int status = 0;
  {
    // Its end runs PetscFinalize (registered by the first solve), then MPI_Finalize.
    const qrl::internal::RankSession session(&argc, &argv);
    ::testing::InitGoogleTest(&argc, argv);
    status = RUN_ALL_TESTS();
  }
  return status;
}
