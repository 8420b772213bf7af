// qrl-package-consumer: uses an installed qrl (find_package(qrl CONFIG)) on a network of its own,
// a perturbed simple cubic lattice (perturbed_cubic.hpp), and prints its stiffness C.
//
//   qrl-package-consumer [perturbation [n]]     defaults 0.05 and 4
//
// Prints C (6×6, Voigt 11 22 33 23 13 12, %.17g) one row per line after "C =", and the cubic
// moduli. With perturbation 0 it also checks C against the exact Born values
// (C11 = k1 + 2 k2, C12 = C44 = k2) and exits 1 if they differ by more than 1e-12. It also writes
// the network as extended XYZ (qrl/export.hpp) into memory and exits 1 unless that has one line
// per particle after the two header lines.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>

#include "perturbed_cubic.hpp"
#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"
#include "qrl/export.hpp"
#include "qrl/network.hpp"
#include "qrl/stiffness.hpp"

int main(int argc, char** argv) {
  consumer::CubicParameters p;
  if (argc > 1) p.perturbation = std::atof(argv[1]);
  if (argc > 2) p.n = std::atoi(argv[2]);
  try {
    const qrl::Network network = consumer::perturbed_cubic(p);
    qrl::validate(network);
    std::printf("perturbed simple cubic: n = %d, perturbation %g, %d particles, %zu bonds\n", p.n,
                p.perturbation, network.particle_count(), network.bonds().size());
    std::ostringstream xyz;
    qrl::write_extended_xyz(xyz, network);
    const std::string text = xyz.str();
    const long lines = static_cast<long>(std::count(text.begin(), text.end(), '\n'));
    std::printf("extended XYZ: %ld lines\n", lines);
    if (lines != network.particle_count() + 2) return 1;
    qrl::StaticOptions options;
    options.solver = qrl::LinearSolver::cholmod;
    const qrl::StiffnessResult result = qrl::static_stiffness(network, options);
    std::printf("C =\n");
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) std::printf(j ? " %.17g" : "%.17g", result.C(i, j));
      std::printf("\n");
    }
    const qrl::Moduli m = qrl::analyze(result.C);
    std::printf("C11 %.10f C12 %.10f C44 %.10f eta %.6f nu %.6f relaxed %d\n", m.C11, m.C12, m.C44,
                m.eta, m.nu, result.diagnostics.relaxed ? 1 : 0);
    if (p.perturbation == 0.0) {
      const double c11 = p.k1 + 2 * p.k2, c12 = p.k2, c44 = p.k2;
      const double error = std::fmax(std::fabs(m.C11 - c11),
                                     std::fmax(std::fabs(m.C12 - c12), std::fabs(m.C44 - c44)));
      std::printf("exact Born values C11 %g C12 %g C44 %g: error %.3g\n", c11, c12, c44, error);
      if (!(error <= 1e-12 * c11)) return 1;
    }
    return 0;
  } catch (const qrl::Error& e) {
    std::fprintf(stderr, "qrl-package-consumer: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qrl-package-consumer: error: %s\n", e.what());
    return 1;
  }
}
