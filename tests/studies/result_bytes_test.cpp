// The bytes that carry a study's results between MPI ranks (studies/result_bytes.hpp) give back
// every field bit for bit, NaN, strings and the recomputed moduli included; a failure comes back as
// the same kind of error with the same message, marked Shared; a short buffer is refused.
#include "studies/result_bytes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "qrl/lattice.hpp"
#include "studies/indexed_runs.hpp"

namespace {

using namespace qrl::internal;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(ResultBytes, ARealizationComesBackBitForBit) {
  qrl::QrlParameters p;
  p.cells = 3;
  qrl::RealizationResult original;
  original.index = 7;
  const qrl::Network network = qrl::make_quasi_random_network(p, 7);
  original.particles = network.particle_count();
  original.bonds = static_cast<long>(network.bonds().size());
  original.generate_seconds = 0.125, original.springs_seconds = 1.0 / 3;
  original.stiffness = qrl::static_stiffness(network);
  original.stiffness.diagnostics.fallback = "a reason, with \"quotes\"\nand a newline";
  original.stiffness.diagnostics.rcond = std::numeric_limits<double>::quiet_NaN();
  original.moduli = qrl::analyze(original.stiffness);

  ByteWriter out;
  put(out, original);
  qrl::RealizationResult back;
  ByteReader in(out.bytes());
  get(in, back);
  EXPECT_TRUE(in.at_end());

  EXPECT_EQ(back.index, 7);
  EXPECT_EQ(back.particles, original.particles);
  EXPECT_EQ(back.bonds, original.bonds);
  EXPECT_TRUE(same_bits(back.springs_seconds, original.springs_seconds));
  for (int i = 0; i < 36; ++i) EXPECT_TRUE(same_bits(back.stiffness.C.data()[i], original.stiffness.C.data()[i]));
  const auto &a = original.stiffness.diagnostics, &b = back.stiffness.diagnostics;
  EXPECT_EQ(b.solver, a.solver);
  EXPECT_EQ(b.stability, a.stability);
  EXPECT_EQ(b.fallback, a.fallback);
  EXPECT_EQ(b.iterations, a.iterations);
  EXPECT_EQ(b.hessian_nonzeros, a.hessian_nonzeros);
  EXPECT_TRUE(std::isnan(b.rcond));
  EXPECT_TRUE(same_bits(b.error_estimate, a.error_estimate));
  EXPECT_TRUE(same_bits(b.residual, a.residual));
  EXPECT_TRUE(same_bits(back.stiffness.timings.total, original.stiffness.timings.total));
  EXPECT_TRUE(same_bits(back.moduli.nu, original.moduli.nu));
  EXPECT_TRUE(same_bits(back.moduli.A_U, original.moduli.A_U));
}

TEST(ResultBytes, AFailureComesBackAsTheSameKindMarkedShared) {
  ByteWriter out;
  put_failure(out, std::make_exception_ptr(qrl::UnstableLattice("floppy, says realization 3")));
  put_failure(out, std::make_exception_ptr(qrl::SolverFailure("estimate 1e-3")));
  ByteReader in(out.bytes());
  try {
    std::rethrow_exception(get_failure(in));
    FAIL() << "no exception";
  } catch (const qrl::UnstableLattice& e) {
    EXPECT_STREQ(e.what(), "floppy, says realization 3");
    EXPECT_NE(dynamic_cast<const SharedAcrossRanks*>(&e), nullptr);
  }
  EXPECT_THROW(std::rethrow_exception(get_failure(in)), qrl::SolverFailure);
  EXPECT_TRUE(in.at_end());
}

TEST(ResultBytes, AShortBufferIsRefused) {
  ByteWriter out;
  out.put(std::string("twelve bytes"));
  const std::string cut = out.bytes().substr(0, out.bytes().size() - 1);
  ByteReader in(cut);
  std::string text;
  EXPECT_THROW(in.get(text), std::runtime_error);
}

// One rank (no MPI started in this process): the study over ranks is the plain one.
TEST(ResultBytes, OneRankRunsEveryIndexInPlace) {
  std::vector<int> done(5, 0);
  const auto errors = run_indexed_over_ranks(
      5, 2, [&](int k) { done[static_cast<size_t>(k)] = k + 1; },
      [](int, ByteWriter&) { FAIL() << "packed with one rank"; },
      [](int, ByteReader&) { FAIL() << "unpacked with one rank"; });
  EXPECT_EQ(done, (std::vector<int>{1, 2, 3, 4, 5}));
  for (const auto& e : errors) EXPECT_EQ(e, nullptr);
  EXPECT_EQ(rank_count(), 1);
}

}  // namespace
