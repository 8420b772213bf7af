#pragma once
// Analysis of a 6×6 stiffness in Voigt order (11, 22, 33, 23, 13, 12) with engineering shear
// strains (σ_I = C_IJ·ε_J, ε_4 = 2ε_23 ...), as in SPEC §4. Moduli (C, K, G, E) are in the units
// of C; eta, nu and A_U are dimensionless.
#include <Eigen/Core>
#include <vector>

namespace qrl {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct Moduli {
  // Cubic averages and the quantities of the paper.
  double C11 = 0, C12 = 0, C44 = 0;
  double eta = 0;  // 2·C44/(C11 − C12); 1 for an isotropic material
  double E = 0;    // (C11 − C12)(C11 + 2·C12)/(C11 + C12)
  double nu = 0;   // C12/(C11 + C12)
  // Voigt, Reuss and Hill averages of the full C.
  double K_V = 0, G_V = 0, K_R = 0, G_R = 0, K_H = 0, G_H = 0;
  double E_H = 0, nu_H = 0;
  double A_U = 0;  // universal anisotropy index 5·G_V/G_R + K_V/K_R − 6
};

// Throws qrl::UnstableLattice if C is not positive definite (the Reuss averages need C⁻¹).
Moduli analyze(const Matrix6d& C);

// The 6×6 stiffness of a cubic material with constants C11, C12, C44 (the one place qrl builds it).
Matrix6d cubic_tensor(double C11, double C12, double C44);

// Moduli from the cubic constants alone (C11, C12, C44 of a cubic material).
Moduli analyze_cubic(double C11, double C12, double C44);

// Mean, sample standard deviation (n − 1; 0 for one sample) and standard error of the mean.
struct Statistic {
  double mean = 0, std = 0, sem = 0;
};
Statistic summarize(const std::vector<double>& samples);

}  // namespace qrl

namespace qrl {

// The scalar results by name, in a fixed order, for tables, JSON and CSV:
// C11 C12 C44 eta E nu K_V G_V K_R G_R K_H G_H E_H nu_H A_U.
struct NamedValue {
  const char* name;
  double value;
};
std::vector<NamedValue> named_values(const Moduli& moduli);

}  // namespace qrl
