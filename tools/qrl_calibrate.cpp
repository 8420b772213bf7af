// qrl-calibrate: the quasi-random lattice parameters for a target Poisson's ratio (and Young's
// modulus): k_dev of isotropy, then c_φ0 (ν below ν₀ ≈ 0.255) or L_min (ν above), then c_L for E.
// Prints the parameters, the achieved η, ν, E with their standard errors, and the qrl-stiffness
// command that recomputes them; --json writes them with the keys of qrl-stiffness's options.
// A thin layer over qrl/calibration.hpp. Exit codes: 0 done, 2 invalid input or a target out
// of reach (the message gives the reachable range), 3 unstable lattice, 4 solver failure, 1 other.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <iostream>
#include <string>
#include <unistd.h>

#include "app/atomic_file.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
#include "app/option_groups.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/tool_main.hpp"
#include "parallel/ranks.hpp"
#include "qrl/calibration.hpp"
#include "qrl/error.hpp"
#include "common/text.hpp"

namespace {

nlohmann::json statistic_json(const qrl::Statistic& s) {
  return {{"mean", s.mean}, {"std", s.std}, {"sem", s.sem}};
}

// What the command line gives.
struct Command {
  qrl::CalibrationOptions o;
  qrl::internal::NumberOptions numbers;
  std::string components = "all", solver_name = "auto", json_file;
  bool quiet = false;
  double nu = 0, E = 0;
};

void add_target_and_lattice_options(CLI::App& app, Command& c) {
  auto& numbers = c.numbers;
  auto& lattice = c.o.lattice;
  numbers.add_real(app, "--nu", c.nu, "target Poisson's ratio (required)", "-1 < nu < 0.5",
                   [](double v) { return v > -1 && v < 0.5; }, false);
  numbers.add_real(app, "--E", c.E,
                   "target Young's modulus, in units of cL/d with --d's length unit (e.g. Pa for "
                   "d in m, cL in N/m); without it c_L = --cL",
                   "E > 0", [](double v) { return v > 0; }, false);
  numbers.add_int(app, "--cells", lattice.cells, "FCC cells per box side N (box N*sqrt(2)*d)", 1,
                  qrl::internal::kMaxCells, false, qrl::internal::kCellsCondition);
  qrl::internal::add_ranged_option(app, numbers, "--kdev", lattice.kdev,
                                   "displacement amplitude k_dev (isotropy, qrl's Fig. 3); ignored with --find-kdev",
                                   qrl::allowed::kdev, false);
  qrl::internal::add_ranged_option(app, numbers, "--acut", lattice.a_cut, "bond cutoff a_cut, in units of d",
                                   qrl::allowed::a_cut, false);
  qrl::internal::add_ranged_option(app, numbers, "--cL", lattice.c_L, "bond stiffness scale c_L when no --E is given",
                                   qrl::allowed::c_L, false);
  qrl::internal::add_ranged_option(app, numbers, "--d", lattice.d, "nearest-neighbour distance d (length unit)",
                                   qrl::allowed::d, false);
  numbers.add_uint64(app, "--seed", lattice.seed, "random seed; realization r uses (seed, r)", false);
  numbers.add_int(app, "--realizations", c.o.realizations, "number of realizations", 1, 1000000, false);
  qrl::internal::add_threads_option(app, numbers, c.o.threads);
}

void add_search_options(CLI::App& app, Command& c) {
  auto& numbers = c.numbers;
  auto& o = c.o;
  app.add_flag("--find-kdev", o.find_kdev,
               "find k_dev with eta = 1 by a root find (no angle springs) in [--kdev-lower, --kdev-upper]");
  numbers.add_real(app, "--kdev-lower", o.kdev_lower, "lower end of the k_dev bracket",
                   "0 <= kdev-lower < 1", [](double v) { return v >= 0 && v < 1; }, false);
  numbers.add_real(app, "--kdev-upper", o.kdev_upper, "upper end of the k_dev bracket",
                   "0 <= kdev-upper < 1", [](double v) { return v >= 0 && v < 1; }, false);
  numbers.add_real(app, "--cphi0-max", o.cphi0_max,
                   "upper end of the c_phi0 bracket (nu below nu0), in cL*d^2", "cphi0-max > 0",
                   [](double v) { return v > 0; }, false);
  numbers.add_real(app, "--lmin-for-cphi0", o.lmin_for_cphi0, "L_min of the c_phi0 branch, in d",
                   "0 <= value < acut", [](double v) { return v >= 0; }, false);
  numbers.add_real(app, "--cphi0-for-lmin", o.cphi0_for_lmin,
                   "c_phi0 of the L_min branch (nu above nu0), in cL*d^2", "value < 0",
                   [](double v) { return v < 0; }, false);
  numbers.add_real(app, "--lmin-step", o.lmin_step,
                   "step of the L_min scan down from acut that brackets the root", "0 < step < 1",
                   [](double v) { return v > 0 && v < 1; }, false);
  numbers.add_real(app, "--nu-tol", o.nu_tolerance, "stop when |nu - target| <= this",
                   "0 < nu-tol < 0.1", [](double v) { return v > 0 && v < 0.1; }, false);
  qrl::internal::add_cg_tol_option(app, numbers, o.solver);
  app.add_option("--components", c.components,
                 "all: the full 6x6 C; cubic: only the e11 and e12 columns (faster, more scatter)")
      ->check(CLI::IsMember(qrl::names_of<qrl::Components>()))
      ->capture_default_str();
  app.add_option("--solver", c.solver_name, "linear solver: auto, cholmod, cg (as qrl-stiffness)")
      ->check(CLI::IsMember({"auto", "cholmod", "cg"}))
      ->capture_default_str();
  app.add_option("--json", c.json_file,
                 "write the calibrated parameters (keys of qrl-stiffness's options) and the "
                 "achieved moduli as JSON to FILE");
  app.add_flag("-q,--quiet", c.quiet, "no progress on stderr");
}

// The largest lattices the root finds evaluate (the most angle springs of either branch) must fit.
void require_memory(const qrl::CalibrationOptions& o) {
  qrl::QrlParameters most_angles = o.lattice, negative = o.lattice;
  most_angles.c_phi0 = o.cphi0_max;
  most_angles.L_min = o.lmin_for_cphi0;
  negative.c_phi0 = o.cphi0_for_lmin;
  negative.L_min = std::min(o.lmin_lowest, negative.a_cut);
  for (const auto& p : {most_angles, negative})
    qrl::internal::require_memory(
      qrl::internal::lattice_memory_case(p, qrl::StiffnessMethod::static_response, o.solver,
                                           o.realizations, o.threads),
      "N = " + std::to_string(o.lattice.cells));
}

void print_result(const Command& c, const qrl::CalibrationResult& r, const std::string& command) {
  const auto& p = r.lattice;
  using qrl::internal::shortest_text;
  std::cout << fmt::format("Calibrated ({} rule; nu0 = {:.5f} without angle springs; {} evaluations, {:.1f} s{}):\n",
                           r.branch == "cphi0" ? "c_phi0 at L_min = " + shortest_text(c.o.lmin_for_cphi0) + " d"
                           : r.branch == "lmin" ? "L_min at c_phi0 = " + shortest_text(c.o.cphi0_for_lmin) + " cL*d^2"
                                                : "no angle springs",
                           r.nu0, r.evaluations.size(), r.wall_seconds,
                           r.converged ? "" : "; NOT converged to the tolerances");
  if (c.o.find_kdev)
    std::cout << fmt::format("  kdev {} found as {}\n", shortest_text(p.kdev),
                             r.kdev_rule == "crossing" ? "the first crossing of eta = 1"
                                                       : "the minimum of eta (eta stays above 1 in the bracket)");
  std::cout << fmt::format("  cells {}, kdev {}, acut {}, cL {}, d {}, cphi0 {}, lmin {}, seed {}, realizations {}\n",
                           p.cells, shortest_text(p.kdev), shortest_text(p.a_cut), shortest_text(p.c_L),
                           shortest_text(p.d), shortest_text(p.c_phi0), shortest_text(p.L_min), p.seed,
                           r.realizations);
  std::cout << fmt::format("Achieved (mean +- standard error over {} realizations):\n", r.realizations);
  std::cout << fmt::format("  nu  {:.5f} +- {:.5f}   (target {})\n", r.nu.mean, r.nu.sem, c.nu);
  std::cout << fmt::format("  eta {:.5f} +- {:.5f}   (isotropic: 1)\n", r.eta.mean, r.eta.sem);
  std::cout << fmt::format("  E   {:.6g} +- {:.3g}   ({}; E at cL = 1: {:.6g})\n", r.E.mean, r.E.sem,
                           c.E > 0 ? fmt::format("target {}", c.E) : "no target", r.E_unit);
  std::cout << "Recompute with:\n  " << command << "\n";
}

nlohmann::json result_json(const Command& c, const qrl::CalibrationResult& r, const std::string& command) {
  const auto& p = r.lattice;
  nlohmann::json j = {{"cells", p.cells},   {"kdev", p.kdev},   {"acut", p.a_cut},
                      {"cL", p.c_L},        {"d", p.d},         {"cphi0", p.c_phi0},
                      {"lmin", p.L_min},    {"seed", p.seed},   {"realizations", r.realizations},
                      {"components", c.components}, {"solver", c.solver_name}};
  nlohmann::json evaluations = nlohmann::json::array();
  for (const auto& e : r.evaluations) {
    nlohmann::json one = {{"stage", e.stage},   {"kdev", e.lattice.kdev}, {"cphi0", e.lattice.c_phi0},
                          {"lmin", e.lattice.L_min}, {"stable", e.stable}, {"seconds", e.seconds}};
    if (e.stable) {
      one["nu"] = statistic_json(e.nu);
      one["eta"] = statistic_json(e.eta);
      one["stability"] = e.stability;
    } else {
      one["message"] = e.message;
    }
    evaluations.push_back(one);
  }
  j["calibration"] = {
      {"target", {{"nu", c.nu}, {"E", c.E > 0 ? nlohmann::json(c.E) : nlohmann::json(nullptr)}}},
      {"achieved", {{"nu", statistic_json(r.nu)}, {"eta", statistic_json(r.eta)}, {"E", statistic_json(r.E)}}},
      {"branch", r.branch},
      {"nu_without_angles", r.nu0},
      {"E_at_cL_1", r.E_unit},
      {"converged", r.converged},
      {"find_kdev", c.o.find_kdev},
      {"kdev_rule", r.kdev_rule},
      {"nu_tolerance", c.o.nu_tolerance},
      {"evaluations", evaluations},
      {"wall_s", r.wall_seconds},
      {"ranks", qrl::internal::rank_count()},
      {"command", command}};
  return j;
}

int run(int argc, char** argv) {
  Command c;
  CLI::App app{"qrl-calibrate: quasi-random lattice parameters (Tsaplin & Kuzkin 2018) for a target "
               "Poisson's ratio and Young's modulus.\nk_dev of isotropy (eta = 1); then c_phi0 at "
               "L_min = 1.7 d for nu below nu0 ~ 0.255 (no angle springs), or L_min at c_phi0 = "
               "-0.11 cL*d^2 above it; then c_L = E / E(c_L = 1). Brent root finds, each "
               "evaluation a static solve over the realizations with the same seed."};
  app.set_help_flag("-h,--help", "Print this help and exit");
  add_target_and_lattice_options(app, c);
  add_search_options(app, c);
  if (const auto stop = qrl::internal::parse_and_check(app, argc, argv, "qrl-calibrate", qrl::internal::kSeeHelpRanges,
                                                       {}, {"--json"}, c.numbers))
    return *stop;
  if (app.count("--nu") == 0) throw qrl::InvalidInput("--nu is required: the target Poisson's ratio, -1 < nu < 0.5");
  if (app.count("--E") > 0 && app.count("--cL") > 0)
    throw qrl::InvalidInput("--cL conflicts with --E: with a target E, c_L is calibrated");
  if (c.o.find_kdev && app.count("--kdev") > 0)
    throw qrl::InvalidInput("--kdev conflicts with --find-kdev (give the bracket with --kdev-lower/--kdev-upper)");
  auto& o = c.o;
  o.target_nu = c.nu;
  require_memory(o);
  o.target_E = c.E;
  o.solver.components = c.components == "cubic" ? qrl::Components::cubic : qrl::Components::all;
  qrl::from_string(c.solver_name, &o.solver.solver);  // auto, cholmod or cg (checked by CLI11)
  if (!c.quiet) {
    o.progress = [](const std::string& line) { std::cerr << "qrl-calibrate: " << line << std::endl; };
    std::cerr << fmt::format("qrl-calibrate: target nu = {}{}; N = {}, {} realization(s), seed {}\n", c.nu,
                             c.E > 0 ? fmt::format(", E = {}", c.E) : "", o.lattice.cells, o.realizations,
                             o.lattice.seed);
  }
  const qrl::CalibrationResult r = qrl::calibrate(o);
  const std::string command = qrl::stiffness_command(r, o.solver);
  print_result(c, r, command);
  if (!c.json_file.empty())
    qrl::internal::write_file_atomically(c.json_file,
                                         [&](std::ostream& out) { out << result_json(c, r, command).dump(2) << "\n"; });
  return r.converged ? 0 : 4;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-calibrate", run, argc, argv); }
