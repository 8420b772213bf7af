// qrl-fracture refuses what it cannot certify (issue 26): a network whose stiffness contrast
// (every 10th bond ×1e14) leaves the first event's load uncertain by more than 1e-8 relative, even
// after a fresh factorisation and refinement, exits 4 naming the event, and writes no output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli/tool.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network_io.hpp"
#include "support/contrast_networks.hpp"
#include "support/lattices.hpp"

namespace {

TEST(FractureToolCertificate, AnUndecidableEventExitsFourWithNoOutput) {
  const qrl_cli_test::TempDir dir;
  const auto network_file = dir.path() / "contrast.qrl";
  {
    std::ofstream out(network_file);
    qrl::write_network(out, qrl::test::with_stiff_bonds(
                                qrl::make_quasi_random_network(qrl::test::lattice(3, 0.67), 0), 1e14, 10));
  }
  const auto result = qrl_cli_test::run_tool({"--network", network_file.string(), "--json", "summary.json", "--csv", "events.csv"},
                                             dir.path().string(), {}, std::chrono::seconds(120),
                                             qrl_cli_test::tool_path("qrl-fracture"));
  ASSERT_TRUE(result.exited) << result.describe();
  EXPECT_EQ(result.exit_code, 4) << result.describe();
  EXPECT_NE(result.err.find("fracture, event 0: which bond breaks next cannot be certified"), std::string::npos)
      << result.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "summary.json"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "events.csv"));
}

}  // namespace
