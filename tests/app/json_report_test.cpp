// The JSON report's diagnostics say what each method measured (issue 25 item 5): dynamic
// relaxation has no estimate of its error, so its error_estimate, solver_error and rounding_error
// are null — not 0.0, which reads as "verified exact" (the old report, for an actual error of
// 5e-5 against CHOLMOD).
#include <gtest/gtest.h>

#include <cmath>

#include "app/json_report.hpp"
#include "qrl/lattice.hpp"
#include "studies/cross_check.hpp"
#include "support/lattices.hpp"

namespace {

TEST(JsonReport, DynamicRelaxationReportsNoErrorEstimate) {
  const qrl::QrlParameters p = qrl::test::lattice(3, 0.5, 0.0);
  qrl::internal::CrossCheck check;
  check.method = "dynamic";
  check.dynamic = qrl::test::paper_dynamic_options(p);
  check.dynamic.tolerance = 1e-3;  // loose: the keys, not the accuracy, are under test
  const qrl::EnsembleResult result =
      qrl::internal::cross_check_network(qrl::make_quasi_random_network(p, 0), check);
  const auto& d = result.realizations.at(0).stiffness.diagnostics;
  EXPECT_TRUE(std::isnan(d.error_estimate));
  EXPECT_TRUE(std::isnan(d.solver_error));
  EXPECT_TRUE(std::isnan(d.rounding_error));
  const nlohmann::json json = qrl::internal::ensemble_json({}, "dynamic", result);
  const nlohmann::json& diagnostics = json["realizations"][0]["diagnostics"];
  for (const char* key : {"error_estimate", "solver_error", "rounding_error"}) {
    SCOPED_TRACE(key);
    ASSERT_TRUE(diagnostics.contains(key));
    EXPECT_TRUE(diagnostics[key].is_null());
  }
}

}  // namespace
