// brief_report: one line per result that says what the result's own fields say.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "qrl/fracture.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace {

qrl::Network small_lattice() {
  qrl::QrlParameters p;
  p.cells = 3;
  return qrl::make_quasi_random_network(p, 0);
}

std::string g6(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void expect_contains(const std::string& line, const std::string& part) {
  EXPECT_NE(line.find(part), std::string::npos) << "'" << part << "' not in: " << line;
}

TEST(BriefReport, StiffnessSaysItsConstantsCertificateAndRoute) {
  qrl::StaticOptions o;
  o.solver = qrl::LinearSolver::cholmod;
  const qrl::StiffnessResult r = qrl::static_stiffness(small_lattice(), o);
  const std::string line = qrl::brief_report(r);
  expect_contains(line, "C11 " + g6(r.paper.C11) + " C12 " + g6(r.paper.C12) + " C44 " + g6(r.paper.C44));
  expect_contains(line, "(full C)");
  expect_contains(line, "error estimate ");
  expect_contains(line, "(cholmod, stability cholesky)");
  EXPECT_EQ(line.find('\n'), std::string::npos);
  o.solver = qrl::LinearSolver::cg;
  o.components = qrl::Components::cubic;
  const std::string cg = qrl::brief_report(qrl::static_stiffness(small_lattice(), o));
  expect_contains(cg, "(cubic entries only)");
  expect_contains(cg, "(cg, stability construction, ");  // every k >= 0: H is PSD as a sum of squares
  expect_contains(cg, " CG iterations)");
}

TEST(BriefReport, FractureSaysWhereAndWhyItEnded) {
  const qrl::FractureResult failed = qrl::quasi_static_fracture(small_lattice());
  const std::string line = qrl::brief_report(failed);
  expect_contains(line, "strength " + g6(failed.strength) + " at strain " + g6(failed.strain_at_peak) + " after " +
                            std::to_string(failed.peak_event + 1) + " breaks");
  expect_contains(line, "failed after " + std::to_string(failed.events.size()) + " breaks (modulus)");
  expect_contains(line, "route update");
  qrl::FractureOptions o;
  o.max_breaks = 5;
  expect_contains(qrl::brief_report(qrl::quasi_static_fracture(small_lattice(), o)),
                  "stopped after 5 breaks, not failed (max breaks)");
}

}  // namespace
