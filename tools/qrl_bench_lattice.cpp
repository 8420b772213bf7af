// qrl-bench-lattice: how long the lattice stages take. Times site generation, the bond search and
// the bond search with angle springs (c_phi0 = 1, L_min = 1.7 d) for one quasi-random lattice,
// best of several runs, and prints the counts with the seconds.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <fmt/core.h>
#include <iostream>
#include <limits>
#include <vector>

#include "app/cli_numbers.hpp"
#include "app/resources.hpp"
#include "app/tool_main.hpp"
#include "qrl/error.hpp"
#include "qrl/lattice.hpp"

namespace {

// The fastest of `repeats` runs of `stage`, in seconds; the result of the last run is kept in `out`.
template <typename Stage, typename Result>
double best_seconds(int repeats, Stage stage, Result& out) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    out = stage();
    const auto stop = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(stop - start).count());
  }
  return best;
}

}  // namespace

static int run(int argc, char** argv) {
  CLI::App app{"Times quasi-random lattice generation, bond search and angle springs."};
  app.set_help_flag("-h,--help", "Print this help and exit");
  qrl::QrlParameters parameters;
  int repeats = 3;
  qrl::internal::NumberOptions numbers;
  numbers.add_int(app, "--cells", parameters.cells, "FCC cells per box side", 1, qrl::internal::kMaxCells,
                  false, "with N*sqrt(2) >= 2*acut");
  numbers.add_real(app, "--kdev", parameters.kdev, "displacement amplitude", "0 <= kdev < 1",
                   [](double v) { return v >= 0 && v < 1; }, false);
  numbers.add_int(app, "--repeats", repeats, "runs per stage; the best is reported",
                  1, 1000000, false);
  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-bench-lattice",
                                                          qrl::internal::kSeeHelp))
    return *stop;
  numbers.convert();

  qrl::validate(parameters);
  const Eigen::Vector3d box = qrl::lattice_box(parameters);
  std::vector<Eigen::Vector3d> sites;
  const double generate = best_seconds(repeats, [&] { return qrl::quasi_random_sites(parameters, 0); }, sites);

  qrl::QrlParameters with_angles = parameters;
  with_angles.c_phi0 = 1.0;
  with_angles.L_min = 1.7;
  qrl::Network bonds_only, bonds_and_angles;
  const double bonds = best_seconds(
      repeats, [&] { return qrl::connect_springs(box, sites, qrl::spring_rules(parameters)); }, bonds_only);
  const double angles = best_seconds(
      repeats, [&] { return qrl::connect_springs(box, sites, qrl::spring_rules(with_angles)); },
      bonds_and_angles);

  fmt::print("quasi-random lattice N = {} (box {:.4f} d), kdev = {}, a_cut = {} d; best of {}\n",
             parameters.cells, box[0] / parameters.d, parameters.kdev, parameters.a_cut, repeats);
  fmt::print("  generate sites           {:>9} particles                      {:.4f} s\n", sites.size(), generate);
  fmt::print("  bonds                    {:>9} bonds                          {:.4f} s\n",
             bonds_only.bonds().size(), bonds);
  fmt::print("  bonds + angles (L_min {}) {:>9} bonds {:>9} angles ({} triangles) {:.4f} s\n",
             with_angles.L_min, bonds_and_angles.bonds().size(), bonds_and_angles.angles().size(),
             bonds_and_angles.angles().size() / 3, angles);
  return 0;
}

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-bench-lattice", run, argc, argv); }
