#include "studies/benchmark.hpp"

#include <Eigen/IterativeLinearSolvers>

#include "common/text.hpp"
#include "mechanics/linear_response.hpp"
#include "mechanics/spring_system.hpp"
#include "qrl/cross_checks.hpp"

namespace qrl::internal {

namespace {

bool starts_with(const std::string& text, const char* prefix) { return text.rfind(prefix, 0) == 0; }

// The paper's dynamic relaxation with central differences (error O(ε²) ≈ 5e-9 at ε = 1e-4), at
// the generated lattice's scales c_L and d_min/d = 1 − k_dev.
StiffnessResult dynamic(const Network& network, const QrlParameters& lattice, double tol) {
  DynamicOptions o;
  o.central_differences = true;
  o.tolerance = tol;
  o.bond_stiffness = lattice.c_L;
  o.dmin_over_d = 1.0 - lattice.kdev;
  const DynamicResult d = dynamic_stiffness(network, o);
  StiffnessResult r;
  r.C = d.C;
  r.timings.solve = d.wall_seconds;
  r.timings.total = d.wall_seconds;
  r.diagnostics.iterations = static_cast<int>(d.total_steps);
  return r;
}

Eigen::Vector3d constants(const Matrix6d& C) {
  const PaperConstants p = paper_constants(C);
  return {p.C11, p.C12, p.C44};
}

}  // namespace

const std::vector<std::string>& bench_solver_names() {
  static const std::vector<std::string> names = {"cholmod-metis",   "cholmod-amd", "cg-two-level",
                                                 "cg-block-jacobi", "cg-jacobi",   "cg-ic"};
  return names;
}

StiffnessResult incomplete_cholesky_cg(const Network& network, double tol) {
  const auto t0 = Clock::now();
  const auto system = make_spring_system(network);
  const auto strain = assemble_strain_response(system);
  const Eigen::SparseMatrix<double> upper = assemble_hessian_blocks(system, 0).upper();
  const Eigen::SparseMatrix<double> H = upper.selfadjointView<Eigen::Upper>();
  StiffnessResult r;
  r.timings.assemble = seconds_since(t0);
  auto t = Clock::now();
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                           Eigen::IncompleteCholesky<double>> cg;
  cg.setTolerance(tol);
  cg.compute(H);
  r.timings.analyse = seconds_since(t);
  t = Clock::now();
  const Eigen::MatrixXd xi = strain.xi.bottomRows(H.rows());
  Eigen::MatrixXd U(xi.rows(), 6);
  for (int j = 0; j < 6; ++j) {
    U.col(j) = cg.solve(xi.col(j));
    r.diagnostics.iterations += static_cast<int>(cg.iterations());
  }
  const Eigen::MatrixXd HU = H * U;
  r.timings.solve = seconds_since(t);
  r.diagnostics.hessian_nonzeros = H.nonZeros();
  r.diagnostics.residual = (HU - xi).norm() / xi.norm();
  r.C = (strain.born - (2.0 * xi.transpose() * U - U.transpose() * HU)) / network.volume();
  r.C = 0.5 * (r.C + r.C.transpose()).eval();
  r.timings.total = seconds_since(t0);
  return r;
}

BenchMeasurement measure_bench_case(const QrlParameters& lattice, const std::string& solver,
                                    double tol) {
  BenchMeasurement m;
  auto t = Clock::now();
  const auto sites = quasi_random_sites(lattice, 0);
  m.generate = seconds_since(t);
  t = Clock::now();
  const Network network = connect_springs(lattice_box(lattice), sites, spring_rules(lattice));
  m.springs = seconds_since(t);
  m.particles = network.particle_count();
  m.bonds = static_cast<long>(network.bonds().size());
  m.angles = static_cast<long>(network.angles().size());
  if (solver == "cg-ic") {
    m.result = incomplete_cholesky_cg(network, tol);
  } else if (starts_with(solver, "dynamic-")) {
    m.result = dynamic(network, lattice, std::stod(solver.substr(8)));
  } else {
    StaticOptions o;
    o.cg_tolerance = solver == "reference" ? 1e-13 : tol;
    o.solver = starts_with(solver, "cholmod") ? LinearSolver::cholmod : LinearSolver::cg;
    o.ordering = solver == "cholmod-amd" ? Ordering::amd : Ordering::metis;
    if (solver == "cg-block-jacobi") o.cg_preconditioner = CgPreconditioner::block_jacobi;
    if (solver == "cg-jacobi") o.cg_preconditioner = CgPreconditioner::jacobi;
    m.result = static_stiffness(network, o);
  }
  return m;
}

bool bench_case_skipped(int cells, const std::string& solver, int max_cholmod, int max_slow) {
  const bool cholmod = starts_with(solver, "cholmod");
  return (cholmod && cells > max_cholmod) || (!cholmod && solver != "cg-two-level" && cells > max_slow);
}

double bench_relative_error(const Matrix6d& C, const Matrix6d& reference) {
  const Eigen::Vector3d a = constants(C), b = constants(reference);
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace qrl::internal
