#include "mechanics/linear_response.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mechanics/energy.hpp"
#include "mechanics/random_network.hpp"
#include "mechanics/spring_system.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {
namespace {

using qrl::test::close_relative;
using qrl::test::Uniform;

// The symmetric strain tensor of a Voigt vector with engineering shear.
Eigen::Matrix3d strain_tensor(const Vector6d& e) {
  Eigen::Matrix3d eps;
  eps << e[0], 0.5 * e[5], 0.5 * e[4],  //
      0.5 * e[5], e[1], 0.5 * e[3],     //
      0.5 * e[4], 0.5 * e[3], e[2];
  return eps;
}

// The affine deformation F = I + ε(e) of particles and box: x → F·x, B → F·diag(L).
struct Deformed {
  Eigen::Matrix3d box;
  Eigen::VectorXd x;
};

Deformed deform(const SpringSystem& system, const Vector6d& e) {
  const Eigen::Matrix3d f = Eigen::Matrix3d::Identity() + strain_tensor(e);
  Deformed d{f * system.box.asDiagonal(), system.positions};
  for (int p = 0; p < system.particles; ++p) d.x.segment<3>(3 * p) = f * d.x.segment<3>(3 * p);
  return d;
}

double strained_energy(const SpringSystem& system, const Vector6d& e) {
  const Deformed d = deform(system, e);
  return evaluate_energy(system, d.box, d.x, nullptr).energy;
}

Eigen::VectorXd strained_gradient(const SpringSystem& system, const Vector6d& e) {
  const Deformed d = deform(system, e);
  Eigen::VectorXd g;
  evaluate_energy(system, d.box, d.x, &g);
  return g;
}

// The full symmetric H from its stored upper triangle.
Eigen::MatrixXd symmetric_from_upper(const Eigen::SparseMatrix<double>& upper) {
  const Eigen::MatrixXd u(upper);
  Eigen::MatrixXd full = u + u.transpose();
  full.diagonal() = u.diagonal();
  return full;
}

SpringSystem rest_system(std::uint64_t seed, int angles = 30) {
  qrl::test::RandomNetworkOptions options;
  options.seed = seed;
  options.angles = angles;
  return make_spring_system(qrl::test::at_rest(qrl::test::random_network(options)));
}

Vector6d unit(int i) { return Vector6d::Unit(i); }

// Ξ column I = ∂(∂E/∂u)/∂e_I at u = 0, by central differences of the gradient with h = 1e-5.
// At rest the gradient is ~Ξ·e, so round-off is ~ε·|q|/h ≈ 1e-11 relative; truncation is
// ~h²·|∂³E|/6, up to ~1e-8 relative for the angle terms (1/sin³θ with sin θ ≥ 0.2; observed
// 5e-11). 1e-7.
TEST(LinearResponse, XiIsTheStrainDerivativeOfTheGradient) {
  const double h = 1e-5;
  for (std::uint64_t seed : {1, 2, 3}) {
    const SpringSystem system = rest_system(seed);
    const StrainResponse response = assemble_strain_response(system);
    ASSERT_EQ(response.xi.rows(), 3 * system.particles);
    Eigen::Matrix<double, Eigen::Dynamic, 6> fd(3 * system.particles, 6);
    for (int i = 0; i < 6; ++i)
      fd.col(i) =
          (strained_gradient(system, h * unit(i)) - strained_gradient(system, -h * unit(i))) /
          (2 * h);
    EXPECT_TRUE(close_relative(response.xi, fd, 1e-7)) << seed;
  }
}

// B = ∂²E/∂e² under affine deformation, by central second differences with h = 1e-5. At rest
// each spring's energy is ½k(q − q0)² with q − q0 ~ h computed to ~ε·q, so round-off is
// ~ε/h ≈ 1e-11 relative (not ε/h² as for a generic function); truncation is ~h²·|∂⁴E|/12,
// up to ~1e-10·(1/sin⁴θ ~ 600)/12 ≈ 5e-9 for the angle terms (observed ≤ 6e-11). 1e-7.
TEST(LinearResponse, BornIsTheSecondStrainDerivativeOfTheEnergy) {
  const double h = 1e-5;
  for (std::uint64_t seed : {1, 2, 3}) {
    const SpringSystem system = rest_system(seed);
    const Matrix6d born = assemble_strain_response(system).born;
    Matrix6d fd;
    const double e0 = strained_energy(system, Vector6d::Zero());
    for (int i = 0; i < 6; ++i) {
      fd(i, i) =
          (strained_energy(system, h * unit(i)) - 2 * e0 + strained_energy(system, -h * unit(i))) /
          (h * h);
      for (int j = 0; j < i; ++j) {
        fd(i, j) = fd(j, i) = (strained_energy(system, h * (unit(i) + unit(j))) -
                               strained_energy(system, h * (unit(i) - unit(j))) -
                               strained_energy(system, h * (unit(j) - unit(i))) +
                               strained_energy(system, -h * (unit(i) + unit(j)))) /
                              (4 * h * h);
      }
    }
    EXPECT_TRUE(close_relative(born, fd, 1e-7)) << seed;
    EXPECT_EQ(born, born.transpose());  // assembled as symmetric rank-one updates
  }
}

// With and without angle springs (the bond-only path skips the angle loop).
TEST(LinearResponse, UpperHessianEqualsTheEnergyHessianAtRest) {
  for (int angles : {0, 30}) {
    for (std::uint64_t seed : {1, 2, 3}) {
      const SpringSystem system = rest_system(seed, angles);
      const Eigen::SparseMatrix<double> upper = assemble_hessian_upper(system);
      const Eigen::SparseMatrix<double> full =
          energy_hessian(system, system.box.asDiagonal(), system.positions);
      ASSERT_EQ(upper.rows(), 3 * system.particles);
      ASSERT_EQ(upper.cols(), 3 * system.particles);
      ASSERT_TRUE(upper.isCompressed());
      // Structure: sorted rows, upper triangle only, and exactly the blocks the springs couple.
      for (int col = 0; col < upper.outerSize(); ++col) {
        for (int k = upper.outerIndexPtr()[col]; k < upper.outerIndexPtr()[col + 1]; ++k) {
          EXPECT_LE(upper.innerIndexPtr()[k], col);
          if (k > upper.outerIndexPtr()[col]) {
            EXPECT_LT(upper.innerIndexPtr()[k - 1], upper.innerIndexPtr()[k]);
          }
        }
      }
      const Eigen::SparseMatrix<double> full_upper = full.triangularView<Eigen::Upper>();
      EXPECT_EQ(upper.nonZeros(), full_upper.nonZeros());
      // Values: at rest energy_hessian's (q − q0) terms are round-off (~ε·q), and the sums are
      // taken in a different order; 1e-13 relative.
      EXPECT_TRUE(close_relative(symmetric_from_upper(upper), Eigen::MatrixXd(full), 1e-13))
          << angles << " " << seed;
    }
  }
}

// Rigid translations cost nothing: H·t = 0, and a strain exerts no net force (Σ_p Ξ_p = 0).
TEST(LinearResponse, TranslationsAreZeroModes) {
  const SpringSystem system = rest_system(4);
  const Eigen::MatrixXd h = symmetric_from_upper(assemble_hessian_upper(system));
  const StrainResponse response = assemble_strain_response(system);
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd t = Eigen::VectorXd::Zero(3 * system.particles);
    for (int p = 0; p < system.particles; ++p) t[3 * p + c] = 1;
    // Each row of H sums ~20 terms of size |H|: round-off ~1e-15 of max|H|.
    EXPECT_LT((h * t).cwiseAbs().maxCoeff(), 1e-13 * h.cwiseAbs().maxCoeff());
    EXPECT_LT((t.transpose() * response.xi).cwiseAbs().maxCoeff(),
              1e-13 * response.xi.cwiseAbs().maxCoeff() * system.particles);
  }
}

// E(F·x0 + u, F·B0) = ½uᵀHu + uᵀΞe + ½eᵀBe + O(t³) for u, e of size t: fixes the sign and
// scaling conventions of Ξ as the solvers use them. With t = 1e-5 the cubic remainder is
// ~|∂³E|·t/6 relative to the quadratic form, below 1e-3 (and a wrong sign of Ξ would be O(1)).
TEST(LinearResponse, QuadraticFormReproducesTheEnergy) {
  const double t = 1e-5;
  const SpringSystem system = rest_system(5);
  const Eigen::MatrixXd h = symmetric_from_upper(assemble_hessian_upper(system));
  const StrainResponse response = assemble_strain_response(system);
  Uniform uniform(55);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd u(3 * system.particles);
    for (Eigen::Index i = 0; i < u.size(); ++i) u[i] = t * uniform(-1, 1);
    Vector6d e;
    for (int i = 0; i < 6; ++i) e[i] = t * uniform(-1, 1);
    Deformed d = deform(system, e);
    d.x += u;
    const double energy = evaluate_energy(system, d.box, d.x, nullptr).energy;
    const double quadratic =
        0.5 * u.dot(h * u) + u.dot(response.xi * e) + 0.5 * e.dot(response.born * e);
    EXPECT_NEAR(energy, quadratic, 1e-3 * std::abs(quadratic)) << trial;
  }
}

void expect_same_response(const SpringSystem& a, const SpringSystem& b) {
  // Same springs, arms computed from different images: round-off only (observed ≤ 5e-16).
  EXPECT_TRUE(close_relative(symmetric_from_upper(assemble_hessian_upper(a)),
                             symmetric_from_upper(assemble_hessian_upper(b)), 1e-13));
  const StrainResponse ra = assemble_strain_response(a);
  const StrainResponse rb = assemble_strain_response(b);
  EXPECT_TRUE(close_relative(ra.xi, rb.xi, 1e-13));
  EXPECT_TRUE(close_relative(ra.born, rb.born, 1e-13));
}

// A cluster in the middle of the box has no bond through the boundary; moved by half a box
// and wrapped, most of them cross it. The response must not notice.
TEST(LinearResponse, SpringsThroughTheBoundaryGiveTheSameResponse) {
  qrl::test::RandomNetworkOptions options;
  options.box = Eigen::Vector3d(6.0, 6.5, 7.0);
  options.region_fraction = 0.4;
  options.particles = 15;
  options.cutoff = 1.6;
  options.min_separation = 0.5;
  const Network inside = qrl::test::at_rest(qrl::test::random_network(options));
  const Network across = qrl::test::translated(inside, 0.5 * options.box);
  const SpringSystem a = make_spring_system(inside);
  const SpringSystem b = make_spring_system(across);
  ASSERT_GT(a.bonds.size(), 10u);
  ASSERT_GT(a.angles.size(), 10u);
  int crossing = 0;
  for (std::size_t s = 0; s < a.bonds.size(); ++s) {
    EXPECT_FALSE(a.bonds[s].shift.vector().any());
    crossing += b.bonds[s].shift.vector().any() ? 1 : 0;
  }
  EXPECT_GT(crossing, static_cast<int>(a.bonds.size()) / 3);
  expect_same_response(a, b);
}

// The same for a network that wraps around the box everywhere, under arbitrary translations.
TEST(LinearResponse, InvariantUnderTranslationWithWrapping) {
  const Network net = qrl::test::at_rest(qrl::test::random_network({}));
  Uniform uniform(66);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Vector3d t(uniform(0, 10), uniform(-10, 0), uniform(0, 5));
    expect_same_response(make_spring_system(net),
                         make_spring_system(qrl::test::translated(net, t)));
  }
}

// conventions §7: the perfect FCC with a_cut = 1.9 d and c = c_L·d/r has no relaxation (every site is an
// inversion centre, so Ξ is round-off) and C = C_Born = B/V with C11 = √2 + 2 + 2√6,
// C12 = C44 = √2/2 + √6. Built by hand here (3 cells per side, the smallest box ≥ 2·a_cut).
TEST(LinearResponse, PerfectFccBornStiffness) {
  const int cells = 3;
  const double a = 1 / std::sqrt(2.0);
  const double side = cells * 2 * a;
  Network net(Eigen::Vector3d::Constant(side));
  for (int n = 0; n < 2 * cells; ++n)
    for (int m = 0; m < 2 * cells; ++m)
      for (int k = 0; k < 2 * cells; ++k)
        if ((n + m + k) % 2 == 0) net.add_particle(a * Eigen::Vector3d(n, m, k));
  for (int i = 0; i < net.particle_count(); ++i)
    for (int j = i + 1; j < net.particle_count(); ++j) {
      const double r = net.minimum_image(net.positions()[j] - net.positions()[i]).norm();
      if (r < 1.9) net.add_bond(i, j, r, 1 / r);
    }
  // 12 + 6 + 24 neighbours, each bond shared by two: 21 per particle.
  ASSERT_EQ(net.bonds().size(), 21u * static_cast<std::size_t>(net.particle_count()));
  const SpringSystem system = make_spring_system(net);
  require_stress_free(system);
  const StrainResponse response = assemble_strain_response(system);
  const Matrix6d c = response.born / net.volume();
  const double c11 = std::sqrt(2.0) + 2 + 2 * std::sqrt(6.0);
  const double c12 = std::sqrt(2.0) / 2 + std::sqrt(6.0);
  Matrix6d expected = Matrix6d::Zero();
  expected.topLeftCorner<3, 3>().setConstant(c12);
  expected.topLeftCorner<3, 3>().diagonal().setConstant(c11);
  expected.bottomRightCorner<3, 3>().diagonal().setConstant(c12);
  // Sums of ~1000 terms: round-off ~1e-14 relative.
  EXPECT_TRUE(close_relative(c, expected, 1e-12));
  // Ξ cancels between opposite neighbours: round-off against its per-bond scale k·r ~ 1.
  EXPECT_LT(response.xi.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(LinearResponse, RequireStressFreeAcceptsARestState) {
  EXPECT_NO_THROW(require_stress_free(rest_system(1)));
}

TEST(LinearResponse, RequireStressFreeNamesTheBondNotAtRest) {
  Network net = qrl::test::at_rest(qrl::test::random_network({}));
  Network off(net.box());
  for (const auto& x : net.positions()) off.add_particle(x);
  const auto& bonds = net.bonds();
  for (std::size_t s = 0; s < bonds.size(); ++s) {
    // Bond 2 relative deviation 1e-8 (> the default 1e-9), bond 1 1e-10 (accepted).
    const double factor = s == 2 ? 1 + 1e-8 : s == 1 ? 1 + 1e-10 : 1;
    off.add_bond(bonds[s].i, bonds[s].j, bonds[s].rest_length * factor, bonds[s].stiffness);
  }
  try {
    require_stress_free(make_spring_system(off));
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& error) {
    const std::string message = error.what();
    const std::string name = "bond 2 (" + std::to_string(bonds[2].i) + "-" +
                             std::to_string(bonds[2].j) + ") is not at rest";
    EXPECT_NE(message.find(name), std::string::npos) << message;
    EXPECT_NE(message.find("stress-free"), std::string::npos) << message;
  }
  EXPECT_NO_THROW(require_stress_free(make_spring_system(off), 1e-7));
}

TEST(LinearResponse, RequireStressFreeNamesTheAngleNotAtRest) {
  const Network net = qrl::test::at_rest(qrl::test::random_network({}));
  Network off(net.box());
  for (const auto& x : net.positions()) off.add_particle(x);
  for (const Bond& b : net.bonds()) off.add_bond(b.i, b.j, b.rest_length, b.stiffness);
  for (std::size_t s = 0; s < net.angles().size(); ++s) {
    const AngleSpring& a = net.angles()[s];
    off.add_angle(a.vertex, a.arm1, a.arm2, a.rest_angle + (s == 5 ? 1e-6 : 0.0), a.stiffness);
  }
  try {
    require_stress_free(make_spring_system(off));
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("angle spring 5 (vertex " + std::to_string(net.angles()[5].vertex)),
              std::string::npos)
        << message;
  }
}

}  // namespace
}  // namespace qrl::internal
