#include "app/option_groups.hpp"

#include "app/resources.hpp"

#include <cmath>

namespace qrl::internal {

void add_ranged_option(CLI::App& app, NumberOptions& numbers, const std::string& flag, double& target,
                       const std::string& what, const RealRange& range, bool generator) {
  numbers.add_real(app, flag, target, what, range.text, [&range](double v) { return range.contains(v); },
                   generator);
}

void add_lattice_options(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice) {
  add_lattice_size_options(app, numbers, lattice);
  add_lattice_scale_options(app, numbers, lattice);
  add_cphi0_option(app, numbers, lattice);
  add_lmin_option(app, numbers, lattice);
}

void add_lattice_size_options(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice) {
  numbers.add_int(app, "--cells", lattice.cells, "FCC cells per box side N (box N*sqrt(2)*d)",
                  1, kMaxCells, true, kCellsCondition);
  add_ranged_option(app, numbers, "--kdev", lattice.kdev, "displacement amplitude k_dev = 1 - d_min/d", allowed::kdev);
  add_ranged_option(app, numbers, "--acut", lattice.a_cut, "bond cutoff a_cut, in units of d", allowed::a_cut);
}

void add_lattice_scale_options(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice) {
  add_ranged_option(app, numbers, "--cL", lattice.c_L, "bond stiffness scale c_L (c_ij = c_L*d/d_ij)", allowed::c_L);
  add_ranged_option(app, numbers, "--d", lattice.d, "nearest-neighbour distance d (length unit)", allowed::d);
}

void add_cphi0_option(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice) {
  add_ranged_option(app, numbers, "--cphi0", lattice.c_phi0,
             "angular stiffness c_phi0, in units of cL*d^2 (0: no angle springs)", allowed::c_phi0);
}

void add_lmin_option(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice) {
  // L_min ≤ a_cut is checked with the whole lattice (validate), once both are read.
  add_ranged_option(app, numbers, "--lmin", lattice.L_min,
             "angle springs on triangles with all sides in (lmin, acut), in units of d", allowed::L_min);
}

void add_fracture_criterion_options(CLI::App& app, NumberOptions& numbers, FractureOptions& fracture,
                                    std::string& load) {
  app.add_option("--load", load, "stress: uniaxial stress s*m(x)m; strain: uniaxial strain e*m(x)m")
      ->check(CLI::IsMember({"stress", "strain"}))
      ->capture_default_str();
  numbers.add_real(app, "--break-strain", fracture.break_strain, "critical elongation strain eps_c of a bond",
                   "0 < eps_c < 1", [](double v) { return v > 0 && v < 1; }, false);
  numbers.add_real(app, "--stop-fraction", fracture.stop_fraction,
                   "stop when the modulus along m is below this fraction of the initial one",
                   "0 < fraction < 1", [](double v) { return v > 0 && v < 1; }, false);
}

void add_stop_at_option(CLI::App& app, std::string& stop_at) {
  app.add_option("--stop-at", stop_at,
                 "failure: break until the modulus along m is below --stop-fraction of the initial "
                 "one; peak: also stop once the peak stress is behind (the modulus along m below "
                 "0.5 of the peak event's and the last 100 events' stresses below 0.95 of the "
                 "peak): the same strength, in a fraction of the breaks")
      ->check(CLI::IsMember({"failure", "peak"}))
      ->capture_default_str();
}

void add_threads_option(CLI::App& app, NumberOptions& numbers, int& threads) {
  numbers.add_int(app, "--threads", threads, "threads in all, BLAS and OpenMP included (0: all cores)",
                  0, 4096, false);
}

void add_cg_tol_option(CLI::App& app, NumberOptions& numbers, StaticOptions& solver) {
  numbers.add_real(app, "--cg-tol", solver.cg_tolerance,
                   "CG relative residual tolerance; the promised relative error of C is 100*tol^2 (estimated for every result, exit 4 when not met)", "0 < cg-tol < 1",
                   [](double v) { return v > 0 && v < 1; }, false);
}

void add_solver_option(CLI::App& app, std::string& solver_name) {
  app.add_option("--solver", solver_name,
                 "linear solver: auto (CG; CHOLMOD below 3000 unknowns, and up to 60000 "
                 "unknowns when some stiffness is negative, to prove stability), cholmod, cg, petsc "
                 "(one lattice across MPI ranks: mpirun -n P; not with --network)")
      ->check(CLI::IsMember({"auto", "cholmod", "cg", "petsc"}))
      ->capture_default_str();
}

}  // namespace qrl::internal
