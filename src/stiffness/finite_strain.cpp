#include "stiffness/finite_strain.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mechanics/linear_response.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

Eigen::Matrix3d voigt_deformation(int J, double e) {
  static const int row[6] = {0, 1, 2, 1, 0, 0};
  static const int col[6] = {0, 1, 2, 2, 2, 1};
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  if (J < 3) {
    F(J, J) += e;
  } else {
    F(row[J], col[J]) += 0.5 * e;
    F(col[J], row[J]) += 0.5 * e;
  }
  return F;
}

Eigen::VectorXd affine_positions(const SpringSystem& system, const Eigen::Matrix3d& F) {
  Eigen::VectorXd x = system.positions;
  for (int p = 0; p < system.particles; ++p) x.segment<3>(3 * p) = F * x.segment<3>(3 * p);
  return x;
}

std::vector<int> load_case_columns(LoadCases cases) {
  return cases == LoadCases::paper ? std::vector<int>{0, 5} : std::vector<int>{0, 1, 2, 3, 4, 5};
}

std::vector<int> relevant_components(LoadCases cases, int J) {
  if (cases == LoadCases::all) return {0, 1, 2, 3, 4, 5};
  if (J == 0) return {0, 1, 2};
  return {J};
}

Matrix6d assemble_stiffness(LoadCases cases, const Matrix6d& columns, double* asymmetry) {
  if (asymmetry != nullptr) *asymmetry = 0;
  if (cases == LoadCases::paper)
    return cubic_tensor(columns(0, 0), 0.5 * (columns(1, 0) + columns(2, 0)), columns(5, 5));
  if (asymmetry != nullptr) *asymmetry = (columns - columns.transpose()).cwiseAbs().maxCoeff();
  return 0.5 * (columns + columns.transpose());
}

SpringSystem prepare_cross_check(const Network& network, const char* who) {
  validate(network);
  if (network.particle_count() < 2)
    throw InvalidInput(std::string(who) + ": the network has " +
                       std::to_string(network.particle_count()) +
                       " particles: the stiffness needs at least 2");
  if (network.bonds().empty())
    throw InvalidInput(std::string(who) + ": the network has no bonds");
  SpringSystem system = make_spring_system(network);
  // Checked in natural units: in the user's, squares of 1e±150 lengths over- or underflow.
  SpringSystem scaled = system;
  rescale(scaled, natural_units(scaled));
  require_stress_free(scaled);
  return system;
}

std::string strain_out_of_range(double strain) {
  if (strain > 0 && strain <= 0.1) return "";
  return "strain = " + std::to_string(strain) + " is out of range: allowed is 0 < strain <= 0.1";
}

}  // namespace qrl::internal
