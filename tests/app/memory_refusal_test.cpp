// The tools' up-front refusal by the memory estimate (app/resources.hpp), and the estimate of the
// PETSc route per rank against its measured peaks.
#include <gtest/gtest.h>

#include "address_sanitizer.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "app/resources.hpp"
#include "qrl/error.hpp"

namespace {

using qrl::internal::MemoryCase;
using qrl::internal::estimate_memory;


constexpr double kMiB = 1048576.0;
// Within ±25 % of each measured peak, as the other routes are held to theirs
// (tests/stiffness/memory_estimate_test.cpp).
constexpr double kLowest = 0.75, kHighest = 1.25;

void expect_calibrated(const MemoryCase& c, double measured_bytes, const std::string& what) {
  const double estimate = estimate_memory(c).resident_bytes;
  EXPECT_GE(estimate, kLowest * measured_bytes) << what << ": estimate " << estimate / measured_bytes << " x measured";
  EXPECT_LE(estimate, kHighest * measured_bytes) << what << ": estimate " << estimate / measured_bytes << " x measured";
}

// --solver petsc, one thread per rank, peak resident memory of the largest rank: each rank under
// /usr/bin/time -f %M, `mpirun --oversubscribe -n P /usr/bin/time … qrl-stiffness --cells N
// --realizations 1 --solver petsc --threads 1 -q`, measured afresh on 2026-12-22 (within 0.3 % of
// issue 17's; estimate / peak 1.011 … 1.148). Here, in one process, the rank count is set by hand.
TEST(MemoryEstimate, MatchesPetscPeaksPerRank) {
  struct Measured {
    int cells, ranks;
    double kb;
  };
  const Measured runs[] = {{20, 1, 292036}, {20, 2, 214092}, {40, 1, 1949476}, {40, 2, 1275844},
                           {40, 3, 881472}, {60, 1, 6212712}, {60, 2, 4156088}};
  for (const auto& r : runs) {
    qrl::QrlParameters p;
    p.cells = r.cells;
    qrl::StaticOptions petsc;
    petsc.solver = qrl::LinearSolver::petsc;
    MemoryCase c = qrl::internal::lattice_memory_case(p, qrl::StiffnessMethod::static_response, petsc, 1, 1);
    EXPECT_EQ(c.ranks, 1);  // no MPI in this process
    c.ranks = r.ranks;      // the estimate of one of them
    expect_calibrated(c, r.kb * 1024,
                      "N = " + std::to_string(r.cells) + " on " + std::to_string(r.ranks) + " ranks");
  }
}

TEST(MemoryEstimate, LatticeCountsFollowTheMeasuredOnes) {
  qrl::QrlParameters p;
  p.cells = 20;
  p.c_phi0 = 1;
  const MemoryCase c = qrl::internal::lattice_memory_case(p, qrl::StiffnessMethod::static_response, {}, 10, 2);
  EXPECT_EQ(c.particles, 32000);
  EXPECT_NEAR(c.bonds / 635416, 1, 0.05);   // data/bench.csv, N = 20
  EXPECT_NEAR(c.angles / 118722, 1, 0.05);  // L_min = 1.7
  EXPECT_EQ(c.concurrent, 2);               // min(realizations, threads)
  p.cells = 4;
  p.L_min = 0;
  const MemoryCase all = qrl::internal::lattice_memory_case(p, qrl::StiffnessMethod::static_response, {}, 1, 1);
  EXPECT_NEAR(all.angles / 87438, 1, 0.15);  // every triangle: the continuum overcounts a little
  p.c_phi0 = 0;
  EXPECT_EQ(qrl::internal::lattice_memory_case(p, qrl::StiffnessMethod::static_response, {}, 1, 1).angles, 0);
}

TEST(MemoryEstimate, RefusesWhatNoMachineHas) {
  qrl::QrlParameters p;
  p.cells = qrl::internal::kMaxCells;
  const MemoryCase c = qrl::internal::lattice_memory_case(p, qrl::StiffnessMethod::static_response, {}, 64, 64);
  try {
    qrl::internal::require_memory(c, "N = 200");
    FAIL() << "not refused";
  } catch (const qrl::InvalidInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("N = 200 (3.2e+07 particles"), std::string::npos) << m;
    EXPECT_NE(m.find("needs ~"), std::string::npos) << m;
    EXPECT_NE(m.find("available"), std::string::npos) << m;
  }
  // At the cap the default cutoff's Hessian blocks fit int indices; a larger cutoff does not.
  EXPECT_LT(c.particles + 2 * c.bonds, 2147483647.0);
  p.a_cut = 2.5;
  const MemoryCase wide = qrl::internal::lattice_memory_case(p, qrl::StiffnessMethod::static_response, {}, 1, 1);
  EXPECT_THROW(qrl::internal::require_memory(wide, "N = 200"), qrl::InvalidInput);
}

// In a child under a 100 MiB address-space limit (ulimit -v), a run of N = 4 (which needs
// more, its 128 MiB BLAS buffer alone) is refused up front, naming the limit.
TEST(MemoryEstimate, RefusesBeyondTheAddressSpaceLimit) {
  if (kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space";
  qrl::QrlParameters p;
  p.cells = 4;
  const MemoryCase c = qrl::internal::lattice_memory_case(p, qrl::StiffnessMethod::static_response, {}, 1, 1);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const rlimit limit{100u << 20, 100u << 20};
    if (::setrlimit(RLIMIT_AS, &limit) != 0) ::_exit(10);
    try {
      qrl::internal::require_memory(c, "N = 4");
    } catch (const qrl::InvalidInput& e) {
      const std::string m = e.what();
      ::_exit(m.find("address space") != std::string::npos && m.find("ulimit -v") != std::string::npos ? 0 : 11);
    }
    ::_exit(12);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10: setrlimit failed, 11: other message, 12: not refused";
}

}  // namespace
