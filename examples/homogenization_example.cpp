// homogenization-example: the homogenized (effective) elastic stiffness of a spring-network
// microstructure, as a homogenization or multiscale (FE²) tool would get it from qrl, through the
// public API (include/qrl) only. Start a tool from here.
//
//   homogenization-example                 a quasi-random lattice: N = 5 cells, k_dev = 0.67, no
//                                          angle springs, 3 realizations averaged
//   homogenization-example NETWORK_FILE    any periodic network in qrl-network v1 (written e.g. by
//                                          `qrl-stiffness --write-network`)
//   homogenization-example --help          usage
//
// What a macroscopic solver needs, and where it comes from:
//   1. the microstructure, a qrl::Network: generated (qrl/lattice.hpp), read (qrl/network_io.hpp)
//      or built in code (Network::add_particle / add_bond / add_angle; see the package consumer
//      installed beside this file). It must be at rest (every spring at its rest length / angle).
//   2. C = qrl::static_stiffness(network).C: the exact relaxed stiffness at that state, 6×6 in
//      Voigt order (11, 22, 33, 23, 13, 12) with engineering shear strains (ε_4 = 2ε_23, ...),
//      σ_I = C_IJ ε_J. Over several realizations of a random lattice, average C (run_ensemble).
//   3. the material law of the macro model, here linear: stress tensor = C : strain tensor, and
//      the energy density W = ½ ε : C : ε (per unit volume of the box).
//   4. units: C is in (stiffness of a bond) / (length), i.e. the network's energy / length³. For a
//      quasi-random lattice made with c_L in N/m and d in m (QrlParameters::c_L, ::d), C is in Pa.
// Exit codes: 0 done, 2 invalid input, 3 unstable lattice, 4 solver failure.
#include <Eigen/Core>
#include <cstdio>
#include <exception>
#include <string>

#include "qrl/elasticity.hpp"
#include "qrl/ensemble.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network.hpp"
#include "qrl/network_io.hpp"
#include "qrl/stiffness.hpp"

namespace {

// The material law a macroscopic model would call at each integration point.
struct LinearElasticMaterial {
  qrl::Matrix6d C;
  Eigen::Matrix3d stress(const Eigen::Matrix3d& strain) const {
    return qrl::voigt_to_stress(C * qrl::strain_to_voigt(strain));
  }
  double energy_density(const Eigen::Matrix3d& strain) const {
    const qrl::Vector6d e = qrl::strain_to_voigt(strain);
    return 0.5 * e.dot(C * e);
  }
};

void print_matrix(const char* title, const qrl::Matrix6d& C) {
  std::printf("%s\n", title);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) std::printf(" %12.6f", C(i, j));
    std::printf("\n");
  }
}

const char* const kUsage =
    "usage: homogenization-example [NETWORK_FILE]\n"
    "  without NETWORK_FILE: a quasi-random lattice (N = 5, k_dev = 0.67, 3 realizations);\n"
    "  with it: that periodic network in qrl-network v1 (\"--\" before a name that starts with -)\n";

int run(int argc, char** argv) {
  // The one argument is a file name; anything that looks like an option is not read as one.
  std::string file;
  bool names_only = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (!names_only && (arg == "-h" || arg == "--help")) {
      std::printf("%s", kUsage);
      return 0;
    }
    if (!names_only && arg == "--") {
      names_only = true;
    } else if (!names_only && arg.size() > 1 && arg[0] == '-') {
      throw qrl::InvalidInput("unknown option '" + arg + "'\n" + kUsage);
    } else if (file.empty()) {
      file = arg;
    } else {
      throw qrl::InvalidInput("more than one network file ('" + file + "', '" + arg + "')\n" + kUsage);
    }
  }
  qrl::Matrix6d C;
  if (!file.empty()) {
    // A given microstructure: one network, one solve.
    const qrl::Network network = qrl::read_network_file(file);
    std::printf("%s: %d particles, %zu bonds, %zu angle springs, box %g x %g x %g\n", file.c_str(),
                network.particle_count(), network.bonds().size(), network.angles().size(),
                network.box().x(), network.box().y(), network.box().z());
    const qrl::StiffnessResult result = qrl::static_stiffness(network);
    std::printf("solver %s, residual %.2e, smallest eigenvalue of C %.6g\n",
                result.diagnostics.solver.c_str(), result.diagnostics.residual,
                result.diagnostics.min_eigenvalue_C);
    C = result.C;
  } else {
    // A random microstructure: average C over realizations (each its own lattice).
    qrl::EnsembleOptions options;
    options.lattice.cells = 5;     // box 5·√2·d ≈ 7.1 d; the paper uses 20 (≈ 28 d)
    options.lattice.kdev = 0.67;   // the paper's isotropic point (η ≈ 1)
    options.lattice.c_phi0 = 0.0;  // no angle springs
    options.realizations = 3;
    const qrl::EnsembleResult ensemble = qrl::run_ensemble(options);
    std::printf("quasi-random lattice, N = %d, k_dev = %g, %zu realizations of %d particles\n",
                options.lattice.cells, options.lattice.kdev, ensemble.realizations.size(),
                ensemble.realizations.front().particles);
    C = ensemble.stiffness_mean;
  }
  print_matrix("C (Voigt 11 22 33 23 13 12, engineering shear; units of stiffness/length):", C);

  // Moduli for a material card: cubic averages, and the isotropic (Hill) fit.
  const qrl::Moduli m = qrl::analyze(C);  // throws qrl::UnstableLattice unless C > 0
  std::printf("cubic: C11 %.6f  C12 %.6f  C44 %.6f  eta %.4f (1 = isotropic)\n", m.C11, m.C12,
              m.C44, m.eta);
  std::printf("isotropic (Hill): K %.6f  G %.6f  E %.6f  nu %.4f  anisotropy index A_U %.4f\n",
              m.K_H, m.G_H, m.E_H, m.nu_H, m.A_U);

  // The macro-scale law at one point: a small strain tensor in, a stress tensor out.
  const LinearElasticMaterial material{C};
  Eigen::Matrix3d strain;
  strain << 1e-3, 2e-4, 0,  //
      2e-4, -3e-4, 0,       //
      0, 0, 0;
  const Eigen::Matrix3d stress = material.stress(strain);
  std::printf("strain (1e-3, -3e-4, 0; shear e12 = 2e-4) -> stress\n");
  for (int i = 0; i < 3; ++i)
    std::printf("  %12.6e %12.6e %12.6e\n", stress(i, 0), stress(i, 1), stress(i, 2));
  std::printf("energy density W = %.6e\n", material.energy_density(strain));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const qrl::InvalidInput& e) {
    std::fprintf(stderr, "homogenization-example: invalid input: %s\n", e.what());
    return 2;
  } catch (const qrl::UnstableLattice& e) {
    std::fprintf(stderr, "homogenization-example: unstable lattice: %s\n", e.what());
    return 3;
  } catch (const qrl::SolverFailure& e) {
    std::fprintf(stderr, "homogenization-example: solver failure: %s\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "homogenization-example: error: %s\n", e.what());
    return 1;
  }
}
