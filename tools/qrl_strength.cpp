// qrl-strength: the strength isotropy study. The same quasi-random lattice broken by sequentially
// linear analysis (qrl-fracture; by default until the peak stress is behind, --stop-at) along the 3 cube axes, the 6 face and 4 body
// diagonals and --random-directions more (uniform on the sphere, seeded), over --realizations;
// prints strength against direction and its spread (max/min, coefficient of variation), and
// writes the runs as CSV, a JSON summary and a PNG. A thin layer over studies/strength_study.
// Exit codes: 0 done, 2 invalid input, 3 unstable lattice, 4 solver failure.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <string>

#include "app/atomic_file.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
#include "app/option_groups.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "qrl_strength/strength_report.hpp"
#include "app/tool_main.hpp"
#include "qrl/error.hpp"
#include "qrl/fracture.hpp"
#include "studies/strength_study.hpp"

namespace {

int run(int argc, char** argv) {
  qrl::internal::StrengthOptions o;
  o.lattice.cells = 5;
  qrl::internal::NumberOptions numbers;
  std::string load = "stress", stop_at = "peak", csv_file, json_file, plot_file;
  bool quiet = false;

  CLI::App app{"qrl-strength: is the strength of a quasi-random lattice isotropic? Breaks the same "
               "lattice (sequentially linear analysis, as qrl-fracture; by default only until the "
               "peak stress is behind, --stop-at) along the cube axes <100>, face diagonals <110>, "
               "body diagonals <111> and random directions, over realizations, and reports strength "
               "against direction and its spread."};
  app.set_help_flag("-h,--help", "Print this help and exit");
  qrl::internal::add_lattice_options(app, numbers, o.lattice);
  numbers.add_uint64(app, "--seed", o.lattice.seed, "random seed; realization r uses (seed, r)", true);
  numbers.add_int(app, "--realizations", o.realizations, "number of realizations", 1, 100000, true);
  numbers.add_int(app, "--random-directions", o.random_directions,
                  "random directions (uniform on the sphere) besides the 13 symmetry directions",
                  0, 100000, false);
  numbers.add_uint64(app, "--direction-seed", o.direction_seed, "seed of the random directions", false);
  qrl::internal::add_fracture_criterion_options(app, numbers, o.fracture, load);
  qrl::internal::add_stop_at_option(app, stop_at);
  qrl::internal::add_threads_option(app, numbers, o.threads);
  app.add_option("--csv", csv_file, "write every run to FILE (CSV)");
  app.add_option("--json", json_file, "write the summary to FILE (JSON)");
  app.add_option("--plot", plot_file, "write strength against direction to FILE (PNG)");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");

  if (const auto stop = qrl::internal::parse_and_check(app, argc, argv, "qrl-strength", qrl::internal::kSeeHelpRanges,
                                                       {}, {"--csv", "--json", "--plot"}, numbers))
    return *stop;
  qrl::from_string(load, &o.fracture.load);  // names checked by CLI11
  qrl::from_string(stop_at, &o.fracture.stop_rule);
  qrl::internal::settle_default_lmin(o.lattice, app.count("--lmin") > 0,
                                     o.lattice.a_cut, o.lattice.c_phi0 != 0);
  qrl::validate(o.lattice);
  qrl::internal::require_memory(qrl::internal::fracture_memory_case(o.lattice, o.realizations, o.threads),
                                "N = " + std::to_string(o.lattice.cells));
  if (!quiet) o.progress = [](const std::string& line) { std::cerr << "qrl-strength: " << line << std::endl; };

  const qrl::internal::StrengthStudy study = qrl::internal::run_strength_study(o);
  std::cout << fmt::format("Strength by sequentially linear fracture (uniaxial {}, break strain {:g}, stop at {}); "
                           "N = {}, k_dev {:g}, c_phi0 {:g}, {} realization(s), {:.1f} s\n",
                           load, o.fracture.break_strain, stop_at, o.lattice.cells, o.lattice.kdev, o.lattice.c_phi0,
                           o.realizations, study.wall_seconds);
  qrl::internal::print_strength_table(std::cout, study);
  if (!csv_file.empty())
    qrl::internal::write_file_atomically(csv_file, [&](std::ostream& out) { qrl::internal::write_strength_csv(out, study); });
  if (!json_file.empty()) {
    const auto j = qrl::internal::strength_json(study);
    qrl::internal::write_file_atomically(json_file, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
  if (!plot_file.empty())
    qrl::internal::plot_strength_png(plot_file, study,
                                     fmt::format("qrl-strength: N = {}, k_dev {:g}, c_phi0 {:g}, {} realizations; "
                                                 "max/min {:.3f}, CV {:.3f}",
                                                 o.lattice.cells, o.lattice.kdev, o.lattice.c_phi0,
                                                 o.realizations, study.max_over_min, study.cv));
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-strength", run, argc, argv); }
