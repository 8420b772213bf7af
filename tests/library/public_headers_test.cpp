// The umbrella header compiles on its own, and qrl/version.hpp says the version the build says.
#include "qrl/qrl.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace {

TEST(PublicHeaders, VersionMatchesTheBuild) {
  std::ifstream in(std::string(QRL_SOURCE_DIR) + "/CMakeLists.txt");
  std::stringstream text;
  text << in.rdbuf();
  std::smatch m;
  const std::string s = text.str();
  ASSERT_TRUE(std::regex_search(s, m, std::regex(R"(project\(qrl VERSION ([0-9]+)\.([0-9]+)\.([0-9]+))")));
  EXPECT_EQ(std::stoi(m[1]), qrl::kVersionMajor);
  EXPECT_EQ(std::stoi(m[2]), qrl::kVersionMinor);
  EXPECT_EQ(std::stoi(m[3]), qrl::kVersionPatch);
  EXPECT_EQ(std::string(qrl::kVersion), std::string(m[1]) + "." + m[2].str() + "." + m[3].str());
}

// The umbrella brings in every part of the API (a use of one name from each header).
TEST(PublicHeaders, UmbrellaDeclaresTheWholeApi) {
  qrl::QrlParameters lattice;
  qrl::StaticOptions static_options;
  qrl::NonlinearOptions nonlinear_options;
  qrl::Network network(Eigen::Vector3d::Ones());
  EXPECT_GT(lattice.cells, 0);
  EXPECT_GT(static_options.cg_tolerance, 0.0);
  EXPECT_GT(nonlinear_options.strain, 0.0);
  EXPECT_EQ(network.particle_count(), 0);
}

}  // namespace
