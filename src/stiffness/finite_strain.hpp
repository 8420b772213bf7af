#pragma once
// Finite homogeneous strains for the cross-checks of qrl/cross_checks.hpp: the deformation of one
// Voigt load case, affine positions, Voigt components of a stress, which columns and stress
// components a set of load cases uses, and C assembled from the measured columns.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mechanics/spring_system.hpp"
#include "qrl/cross_checks.hpp"
#include "qrl/network.hpp"

namespace qrl::internal {

// F = I + ε_ij for the Voigt strain e_J = e (engineering shear: e_6 = e is ε_12 = ε_21 = e/2).
Eigen::Matrix3d voigt_deformation(int J, double e);

// x → F·x for every particle of the reference positions.
Eigen::VectorXd affine_positions(const SpringSystem& system, const Eigen::Matrix3d& F);

// Voigt indices of the strained columns: {0, 5} (paper) or 0..5 (all).
std::vector<int> load_case_columns(LoadCases cases);

// Stress components that column J uses: {0, 1, 2} for J = 0 and {5} for J = 5 (paper), all six
// for LoadCases::all.
std::vector<int> relevant_components(LoadCases cases, int J);

// C from the measured columns (the others ignored): for `paper` the cubic tensor of C_11,
// mean(C_21, C_31) and C_66, as static's Components::cubic; for `all` ½(C + Cᵀ) with
// max|C − Cᵀ| in *asymmetry.
Matrix6d assemble_stiffness(LoadCases cases, const Matrix6d& columns, double* asymmetry);

// validate(network), at least two particles and one bond, stress-free reference (throws
// qrl::InvalidInput otherwise); the network as the mechanics works on it.
SpringSystem prepare_cross_check(const Network& network, const char* who);

// Empty when 0 < strain ≤ 0.1 (finite); otherwise what is wrong and the allowed range.
std::string strain_out_of_range(double strain);

}  // namespace qrl::internal
