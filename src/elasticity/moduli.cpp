#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"

namespace qrl {

namespace {

// E and ν of an isotropic material from its bulk and shear moduli.
void hill_engineering(Moduli& m) {
  m.E_H = 9.0 * m.K_H * m.G_H / (3.0 * m.K_H + m.G_H);
  m.nu_H = (3.0 * m.K_H - 2.0 * m.G_H) / (2.0 * (3.0 * m.K_H + m.G_H));
}

void cubic_engineering(Moduli& m) {
  m.eta = 2.0 * m.C44 / (m.C11 - m.C12);
  m.E = (m.C11 - m.C12) * (m.C11 + 2.0 * m.C12) / (m.C11 + m.C12);
  m.nu = m.C12 / (m.C11 + m.C12);
}

}  // namespace

namespace {

Moduli analyze_near_one(const Matrix6d& C);

// A power of two near `largest` (1 if it is not finite and positive). Moduli are computed on C over
// it (exact), then scaled back: products such as (C11 − C12)(C11 + 2·C12) and the compliance would
// overflow or underflow for C near the ends of the double range.
double unit_near(double largest) {
  return (std::isfinite(largest) && largest > 0) ? std::ldexp(1.0, std::ilogb(largest)) : 1.0;
}

void scale_stresses(Moduli& m, double unit) {
  for (double* stress : {&m.C11, &m.C12, &m.C44, &m.E, &m.K_V, &m.G_V, &m.K_R, &m.G_R, &m.K_H, &m.G_H, &m.E_H})
    *stress *= unit;
}

}  // namespace

Moduli analyze(const Matrix6d& C) {
  const double unit = unit_near(C.cwiseAbs().maxCoeff());
  Moduli m = analyze_near_one(C / unit);
  scale_stresses(m, unit);
  return m;
}

PaperConstants paper_constants(const Matrix6d& C) { return {C(0, 0), 0.5 * (C(1, 0) + C(2, 0)), C(5, 5)}; }

Moduli analyze_paper(const PaperConstants& c) {
  const double unit = unit_near(std::max({std::abs(c.C11), std::abs(c.C12), std::abs(c.C44)}));
  Moduli m;
  m.C11 = c.C11 / unit;
  m.C12 = c.C12 / unit;
  m.C44 = c.C44 / unit;
  if (!(m.C44 > 0 && m.C11 - m.C12 > 0 && m.C11 + 2.0 * m.C12 > 0)) {
    char value[128];
    std::snprintf(value, sizeof value, "C11 = %g, C12 = %g, C44 = %g", c.C11, c.C12, c.C44);
    throw UnstableLattice(std::string("the measured constants ") + value +
                          " (C11 = C_11, C12 = (C_21 + C_31)/2, C44 = C_66) describe no stable "
                          "cubic material (C44 > 0, C11 - C12 > 0, C11 + 2*C12 > 0 needed): the "
                          "network is mechanically unstable, or far from cubic");
  }
  cubic_engineering(m);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double* average : {&m.K_V, &m.G_V, &m.K_R, &m.G_R, &m.K_H, &m.G_H, &m.E_H, &m.nu_H, &m.A_U})
    *average = nan;
  scale_stresses(m, unit);
  return m;
}

namespace {

Moduli analyze_near_one(const Matrix6d& C) {
  const Matrix6d sym = 0.5 * (C + C.transpose());
  const double min_eigenvalue = Eigen::SelfAdjointEigenSolver<Matrix6d>(sym).eigenvalues()(0);
  if (!(min_eigenvalue > 0.0)) {
    char value[32];
    std::snprintf(value, sizeof value, "%g", min_eigenvalue);
    throw UnstableLattice(std::string("the stiffness C is not positive definite (smallest eigenvalue ") + value +
                          "): the network is mechanically unstable under some homogeneous strain");
  }
  Moduli m;
  m.C11 = (sym(0, 0) + sym(1, 1) + sym(2, 2)) / 3.0;
  m.C12 = (sym(0, 1) + sym(0, 2) + sym(1, 2)) / 3.0;
  m.C44 = (sym(3, 3) + sym(4, 4) + sym(5, 5)) / 3.0;
  cubic_engineering(m);

  const double a = sym(0, 0) + sym(1, 1) + sym(2, 2);
  const double b = sym(0, 1) + sym(0, 2) + sym(1, 2);
  const double c = sym(3, 3) + sym(4, 4) + sym(5, 5);
  m.K_V = (a + 2.0 * b) / 9.0;
  m.G_V = (a - b + 3.0 * c) / 15.0;
  const Matrix6d S = sym.inverse();  // compliance; engineering shear makes S_44 = 1/C_44 for cubic
  const double sa = S(0, 0) + S(1, 1) + S(2, 2);
  const double sb = S(0, 1) + S(0, 2) + S(1, 2);
  const double sc = S(3, 3) + S(4, 4) + S(5, 5);
  m.K_R = 1.0 / (sa + 2.0 * sb);
  m.G_R = 15.0 / (4.0 * sa - 4.0 * sb + 3.0 * sc);
  m.K_H = 0.5 * (m.K_V + m.K_R);
  m.G_H = 0.5 * (m.G_V + m.G_R);
  hill_engineering(m);
  m.A_U = 5.0 * m.G_V / m.G_R + m.K_V / m.K_R - 6.0;
  return m;
}

}  // namespace

double relative_difference(const Matrix6d& a, const Matrix6d& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

Matrix6d cubic_tensor(double C11, double C12, double C44) {
  Matrix6d C = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) C(i, j) = (i == j) ? C11 : C12;
    C(i + 3, i + 3) = C44;
  }
  return C;
}

Moduli analyze_cubic(double C11, double C12, double C44) { return analyze(cubic_tensor(C11, C12, C44)); }

}  // namespace qrl

namespace qrl {

std::vector<NamedValue> named_values(const Moduli& m) {
  return {{"C11", m.C11}, {"C12", m.C12}, {"C44", m.C44}, {"eta", m.eta},   {"E", m.E},
          {"nu", m.nu},   {"K_V", m.K_V}, {"G_V", m.G_V}, {"K_R", m.K_R},   {"G_R", m.G_R},
          {"K_H", m.K_H}, {"G_H", m.G_H}, {"E_H", m.E_H}, {"nu_H", m.nu_H}, {"A_U", m.A_U}};
}

}  // namespace qrl
