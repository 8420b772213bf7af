#pragma once
// An independent, higher-precision check of the static stiffness for small networks (used by
// tests/studies/extreme_cases_test.cpp and qrl-extreme; header-only, not part of the library):
// the Hessian H, the non-affine force matrix Ξ and the Born term B are assembled in long double
// (x87 extended: 64-bit significand, unit round-off 5.4e-20) straight from the network's
// positions and springs — neither mechanics/linear_response nor CHOLMOD nor CG is used — and
// C = (B − ΞᵀH⁻¹Ξ)/V follows from a dense long-double Cholesky factorisation of H with particle
// 0 removed (translations fixed, as in static_stiffness).
//
// At the stress-free reference every spring (bond length r or angle θ, stiffness k) contributes
// k·g⊗g, with g the gradient of r or θ with respect to the particle displacements and the six
// Voigt strains (engineering shear: under e_J, an arm a moves by ε·a with ε_ij = ε_ji = e_J/2):
//   ∂q/∂x_to = ∂q/∂a,  ∂q/∂x_from = −∂q/∂a,  ∂q/∂e_(ii) = (∂q/∂a)_i a_i,
//   ∂q/∂e_(ij) = ½((∂q/∂a)_i a_j + (∂q/∂a)_j a_i);
//   bond: ∂r/∂a = a/|a|;  angle at i between arms a, b: ∂θ/∂a = (cos θ·â − b̂)/(|a|·sin θ).
// Arms are formed in long double from the double positions (x_to − x_from, then the minimum
// image), so the only double rounding left is that of the input data itself.
//
// Dense: memory (3N)²·16 bytes and O((3N)³/3) long-double operations — N ≤ ~500 particles
// (N = 4 cells, 256 particles: 765 unknowns, well under a second).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/network.hpp"

namespace qrl::internal {

struct ExtendedPrecisionStiffness {
  Matrix6d C = Matrix6d::Zero();     // (B − ΞᵀH⁻¹Ξ)/V; NaN when H is not positive definite
  // The same as a sum of relaxed spring energies, Σ k·δ·δᵀ/V with δ = g_ε − g_u·U, U = H⁻¹Ξ: no
  // cancellation between B and ΞᵀH⁻¹Ξ, so it stays accurate where stiffness contrast makes
  // B/C large (C above loses about ε_LD·B/C of itself there).
  Matrix6d C_spring_sum = Matrix6d::Zero();
  Matrix6d born = Matrix6d::Zero();  // B/V
  bool positive_definite = false;    // the long-double Cholesky of H succeeded
  // (min diag L / max diag L)² of that factor, the quantity CHOLMOD reports as rcond.
  double rcond = std::numeric_limits<double>::quiet_NaN();
};

namespace extended_detail {

using LD = long double;
using Vec3L = Eigen::Matrix<LD, 3, 1>;
using Vec6L = Eigen::Matrix<LD, 6, 1>;
using MatL = Eigen::Matrix<LD, Eigen::Dynamic, Eigen::Dynamic>;

inline Vec3L arm(const Network& net, int from, int to) {
  Vec3L a;
  for (int c = 0; c < 3; ++c) {
    const LD L = static_cast<LD>(net.box()(c));
    LD d = static_cast<LD>(net.positions()[static_cast<size_t>(to)](c)) -
           static_cast<LD>(net.positions()[static_cast<size_t>(from)](c));
    d -= L * std::nearbyint(d / L);
    a(c) = d;
  }
  return a;
}

// Adds the strain gradient of a spring coordinate whose gradient with respect to arm a is g.
inline void add_strain_gradient(const Vec3L& g, const Vec3L& a, Vec6L& ge) {
  static const int row[6] = {0, 1, 2, 1, 0, 0};
  static const int col[6] = {0, 1, 2, 2, 2, 1};
  for (int J = 0; J < 6; ++J)
    ge(J) += J < 3 ? g(J) * a(J) : LD(0.5) * (g(row[J]) * a(col[J]) + g(col[J]) * a(row[J]));
}

struct Term {
  int particle[3];
  Vec3L gradient[3] = {Vec3L::Zero(), Vec3L::Zero(), Vec3L::Zero()};
  int count = 0;
  Vec6L strain = Vec6L::Zero();
  LD stiffness = 0;
};

inline void accumulate(const Term& t, MatL& H, Eigen::Matrix<LD, Eigen::Dynamic, 6>& xi,
                       Eigen::Matrix<LD, 6, 6>& B) {
  B += t.stiffness * t.strain * t.strain.transpose();
  for (int p = 0; p < t.count; ++p) {
    const Eigen::Index rp = 3 * static_cast<Eigen::Index>(t.particle[p]);
    xi.middleRows<3>(rp) += t.stiffness * t.gradient[p] * t.strain.transpose();
    for (int q = 0; q < t.count; ++q) {
      const Eigen::Index rq = 3 * static_cast<Eigen::Index>(t.particle[q]);
      H.block<3, 3>(rp, rq) += t.stiffness * t.gradient[p] * t.gradient[q].transpose();
    }
  }
}

}  // namespace extended_detail

// Expects a valid network at rest (as static_stiffness does; not checked here).
inline ExtendedPrecisionStiffness extended_precision_stiffness(const Network& net) {
  using namespace extended_detail;
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(net.particle_count());
  MatL H = MatL::Zero(n, n);
  Eigen::Matrix<LD, Eigen::Dynamic, 6> xi = Eigen::Matrix<LD, Eigen::Dynamic, 6>::Zero(n, 6);
  Eigen::Matrix<LD, 6, 6> B = Eigen::Matrix<LD, 6, 6>::Zero();
  std::vector<Term> terms;
  terms.reserve(net.bonds().size() + net.angles().size());
  for (const Bond& b : net.bonds()) {
    const Vec3L a = arm(net, b.i, b.j);
    const Vec3L g = a / a.norm();
    Term t;
    t.count = 2;
    t.particle[0] = b.i;
    t.particle[1] = b.j;
    t.gradient[0] = -g;
    t.gradient[1] = g;
    add_strain_gradient(g, a, t.strain);
    t.stiffness = static_cast<LD>(b.stiffness);
    accumulate(t, H, xi, B);
    terms.push_back(t);
  }
  for (const AngleSpring& s : net.angles()) {
    const Vec3L a = arm(net, s.vertex, s.arm1), b = arm(net, s.vertex, s.arm2);
    const LD la = a.norm(), lb = b.norm();
    const Vec3L ua = a / la, ub = b / lb;
    const LD cosine = ua.dot(ub), sine = ua.cross(ub).norm();
    const Vec3L ga = (cosine * ua - ub) / (la * sine), gb = (cosine * ub - ua) / (lb * sine);
    Term t;
    t.count = 3;
    t.particle[0] = s.vertex;
    t.particle[1] = s.arm1;
    t.particle[2] = s.arm2;
    t.gradient[0] = -(ga + gb);
    t.gradient[1] = ga;
    t.gradient[2] = gb;
    add_strain_gradient(ga, a, t.strain);
    add_strain_gradient(gb, b, t.strain);
    t.stiffness = static_cast<LD>(s.stiffness);
    accumulate(t, H, xi, B);
    terms.push_back(t);
  }
  const LD volume = static_cast<LD>(net.box()(0)) * static_cast<LD>(net.box()(1)) *
                    static_cast<LD>(net.box()(2));
  ExtendedPrecisionStiffness out;
  out.born = (B / volume).cast<double>();
  const Eigen::Index m = n - 3;
  const Eigen::LLT<MatL> llt(H.bottomRightCorner(m, m));
  out.positive_definite = llt.info() == Eigen::Success;
  if (!out.positive_definite) {
    out.C.setConstant(std::numeric_limits<double>::quiet_NaN());
    out.C_spring_sum = out.C;
    return out;
  }
  const auto d = llt.matrixLLT().diagonal();
  const LD ratio = d.minCoeff() / d.maxCoeff();
  out.rcond = static_cast<double>(ratio * ratio);
  const Eigen::Matrix<LD, Eigen::Dynamic, 6> x = xi.bottomRows(m);
  const Eigen::Matrix<LD, Eigen::Dynamic, 6> U = llt.solve(x);
  const Eigen::Matrix<LD, 6, 6> C = (B - x.transpose() * U) / volume;
  out.C = (LD(0.5) * (C + C.transpose())).cast<double>();
  Eigen::Matrix<LD, 6, 6> sum = Eigen::Matrix<LD, 6, 6>::Zero();
  for (const Term& t : terms) {
    Vec6L delta = t.strain;
    for (int p = 0; p < t.count; ++p)
      if (t.particle[p] != 0)  // particle 0 is fixed
        delta -= U.middleRows<3>(3 * static_cast<Eigen::Index>(t.particle[p] - 1)).transpose() * t.gradient[p];
    sum += t.stiffness * delta * delta.transpose();
  }
  out.C_spring_sum = (sum / volume).cast<double>();
  return out;
}

}  // namespace qrl::internal
