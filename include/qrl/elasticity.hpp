#pragma once
// Analysis of a 6×6 stiffness in Voigt order (11, 22, 33, 23, 13, 12) with engineering shear
// strains (σ_I = C_IJ·ε_J, ε_4 = 2ε_23 ...), as in conventions §4. Moduli (C, K, G, E) are in the units
// of C; eta, nu and A_U are dimensionless.
#include <Eigen/Core>
#include <vector>

namespace qrl {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Voigt vectors in the order of C (11, 22, 33, 23, 13, 12), of the symmetric part of a tensor:
//   strain_to_voigt   (ε11, ε22, ε33, 2ε23, 2ε13, 2ε12), engineering shear, so that σ = C·ε;
//   stress_to_voigt   (σ11, σ22, σ33, σ23, σ13, σ12);
// voigt_to_strain and voigt_to_stress are their inverses (symmetric tensors).
Vector6d strain_to_voigt(const Eigen::Matrix3d& strain);
Vector6d stress_to_voigt(const Eigen::Matrix3d& stress);
Eigen::Matrix3d voigt_to_strain(const Vector6d& strain);
Eigen::Matrix3d voigt_to_stress(const Vector6d& stress);

struct Moduli {
  // The paper's quantities. From analyze(C): the cubic averages C11 = mean(C_11, C_22, C_33),
  // C12 = mean(C_12, C_13, C_23), C44 = mean(C_44, C_55, C_66). From analyze_paper: the paper's
  // constants of the applied columns (PaperConstants). eta, E and nu follow from them alike.
  double C11 = 0, C12 = 0, C44 = 0;
  double eta = 0;  // 2·C44/(C11 − C12); 1 for an isotropic material
  double E = 0;    // (C11 − C12)(C11 + 2·C12)/(C11 + C12)
  double nu = 0;   // C12/(C11 + C12)
  // Voigt, Reuss and Hill averages of the full C (NaN from analyze_paper: they need all of C).
  double K_V = 0, G_V = 0, K_R = 0, G_R = 0, K_H = 0, G_H = 0;
  double E_H = 0, nu_H = 0;
  double A_U = 0;  // universal anisotropy index 5·G_V/G_R + K_V/K_R − 6
};

// Throws qrl::UnstableLattice if C is not positive definite (the Reuss averages need C⁻¹).
Moduli analyze(const Matrix6d& C);

// max|a − b| / max|b|: how far a stiffness a is from the reference b, relative to b's largest
// entry (the measure of qrl's accuracy promises, StiffnessDiagnostics::error_estimate).
double relative_difference(const Matrix6d& a, const Matrix6d& b);

// The 6×6 stiffness of a cubic material with constants C11, C12, C44 (the one place qrl builds it).
Matrix6d cubic_tensor(double C11, double C12, double C44);

// Moduli from the cubic constants alone (C11, C12, C44 of a cubic material).
Moduli analyze_cubic(double C11, double C12, double C44);

// The paper's constants (Tsaplin & Kuzkin 2018), read off the two strains it applies, e_1 = ε_11
// and e_6 = 2ε_12: C11 = C_11, C12 = (C_21 + C_31)/2, C44 = C_66. They are what
// `--components cubic` and `--load-cases paper` measure. For a cubic C they are its constants; for
// any other (a finite QRL) they describe one direction, not the cubic averages of analyze().
struct PaperConstants {
  double C11 = 0, C12 = 0, C44 = 0;
};
PaperConstants paper_constants(const Matrix6d& C);

// Moduli from the paper's constants alone: C11, C12, C44 as given, eta, E and nu from them; the
// Voigt, Reuss and Hill averages and A_U need the full C and are NaN. Throws qrl::UnstableLattice
// unless C44 > 0, C11 − C12 > 0 and C11 + 2·C12 > 0 (else C_66 ≤ 0 shows C is not positive
// definite, or the constants describe no stable cubic material and eta, E, nu mean nothing).
Moduli analyze_paper(const PaperConstants& constants);

// Mean, sample standard deviation (n − 1; 0 for one sample) and standard error of the mean;
// all NaN if any sample is NaN (not measured).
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
