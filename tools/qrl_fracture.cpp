// qrl-fracture: quasi-static brittle fracture of one lattice (or --network) loaded along one
// direction, by sequentially linear analysis (qrl/fracture.hpp): bonds break one at a time where
// the exact relaxed response first stretches one to --break-strain. Writes the events as CSV, the
// stress-strain curve as PNG, the broken bonds as VTK (ParaView shows the crack) and a JSON
// summary (strength, strain at peak, breaks to peak and to failure). A thin layer over
// qrl/fracture.hpp. Exit codes: 0 done, 2 invalid input, 3 unstable lattice, 4 solver failure.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <climits>
#include <iostream>
#include <string>

#include "app/atomic_file.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
#include "app/fracture_report.hpp"
#include "app/option_groups.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/tool_main.hpp"
#include "io/fracture_output.hpp"
#include "io/network_file.hpp"
#include "qrl/error.hpp"
#include "qrl/fracture.hpp"
#include "qrl/lattice.hpp"

namespace {

int run(int argc, char** argv) {
  qrl::QrlParameters lattice;
  lattice.cells = 10;
  qrl::FractureOptions o;
  qrl::internal::NumberOptions numbers;
  std::string network_file, direction_text = "1,0,0", load = "stress", route = "auto", stop_at = "failure";
  std::string csv_file, plot_file, vtk_file, json_file;
  int realization = 0;
  int max_breaks = static_cast<int>(o.max_breaks);
  bool quiet = false;

  CLI::App app{"qrl-fracture: quasi-static brittle fracture of a quasi-random lattice (or any "
               "periodic spring network) by sequentially linear analysis.\nLoaded monotonically "
               "along --direction m (uniaxial stress, or uniaxial strain with --load strain); the "
               "bond whose elongation strain (r - r0)/r0 first reaches --break-strain breaks "
               "(compression never breaks a bond; its angle springs go with it), and the damaged "
               "network is loaded again, until the modulus along m falls below --stop-fraction of "
               "its initial value (or, with --stop-at peak, once the peak stress is behind). Each state is the exact relaxed linear response; breaks are "
               "rank-one updates of it (--route)."};
  app.set_help_flag("-h,--help", "Print this help and exit");
  qrl::internal::add_lattice_size_options(app, numbers, lattice);
  qrl::internal::add_lattice_scale_options(app, numbers, lattice);
  qrl::internal::add_cphi0_option(app, numbers, lattice);
  qrl::internal::add_lmin_option(app, numbers, lattice);
  numbers.add_uint64(app, "--seed", lattice.seed, "random seed; realization r uses (seed, r)", true);
  numbers.add_int(app, "--realization", realization, "which realization of the seed to break",
                  0, 1000000, true);
  app.add_option("--network", network_file,
                 "read the network from FILE (qrl-network v1) instead of generating one");
  app.add_option("--direction", direction_text, "load direction m as x,y,z (normalised)")->capture_default_str();
  qrl::internal::add_fracture_criterion_options(app, numbers, o, load);
  numbers.add_int(app, "--max-breaks", max_breaks, "stop after this many breaks", 1,
                  INT_MAX, false);
  qrl::internal::add_stop_at_option(app, stop_at);
  app.add_option("--route", route,
                 "auto (= update), update (rank-one updates of the response and of CHOLMOD's "
                 "factor) or refactorize (a new factorisation per removed spring: the reference)")
      ->check(CLI::IsMember({"auto", "update", "refactorize"}))
      ->capture_default_str();
  app.add_option("--csv", csv_file, "write the events to FILE (CSV: event,bond,i,j,load,strain_m,stress_m,modulus,...)");
  app.add_option("--plot", plot_file, "write the stress-strain curve of the events to FILE (PNG)");
  app.add_option("--vtk", vtk_file, "write the broken bonds to FILE (legacy VTK, for ParaView)");
  app.add_option("--json", json_file, "write the summary to FILE (JSON)");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");

  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-fracture",
                                                          qrl::internal::kSeeHelpRanges))
    return *stop;
  qrl::internal::check_file_options(app, {"--network"}, {"--csv", "--plot", "--vtk", "--json"});
  numbers.convert();
  if (!network_file.empty() && !numbers.given_generator_options().empty())
    throw qrl::InvalidInput("--network conflicts with " + numbers.given_generator_options() +
                            ": those options generate a lattice");
  const auto parts = qrl::internal::split_list(direction_text, ',');
  if (parts.size() != 3)
    throw qrl::InvalidInput("--direction '" + direction_text + "': expected three numbers x,y,z");
  for (int d = 0; d < 3; ++d)
    o.direction(d) = qrl::internal::parse_real("--direction", parts[static_cast<size_t>(d)], "finite numbers, not all 0");
  o.max_breaks = max_breaks;
  qrl::from_string(load, &o.load);  // names checked by CLI11
  qrl::from_string(route, &o.route);
  qrl::from_string(stop_at, &o.stop_rule);
  std::string why;
  if (!o.is_valid(&why)) throw qrl::InvalidInput("--" + why);
  auto progress = [quiet](const std::string& line) {
    if (!quiet) std::cerr << "qrl-fracture: " << line << std::endl;
  };
  o.progress = progress;

  qrl::StaticOptions cholmod;  // the memory model of a factorisation of the same network
  cholmod.solver = qrl::LinearSolver::cholmod;
  qrl::Network network;
  nlohmann::json parameters;
  if (!network_file.empty()) {
    network = qrl::internal::read_network_to_solve(network_file);
    parameters = {{"network", network_file}};
  } else {
    qrl::internal::settle_default_lmin(lattice, app.count("--lmin") > 0, lattice.a_cut, lattice.c_phi0 != 0);
    qrl::validate(lattice);
    qrl::internal::require_memory(qrl::internal::lattice_memory_case(lattice, "static", cholmod, 1, 1),
                                  "N = " + std::to_string(lattice.cells));
    network = qrl::make_quasi_random_network(lattice, realization);
    parameters = {{"cells", lattice.cells}, {"kdev", lattice.kdev},   {"acut", lattice.a_cut},
                  {"cL", lattice.c_L},      {"d", lattice.d},         {"cphi0", lattice.c_phi0},
                  {"lmin", lattice.L_min},  {"seed", lattice.seed},   {"realization", realization}};
  }
  qrl::internal::require_memory(qrl::internal::network_memory_case(network, "static", cholmod, 1), "the network");
  progress(fmt::format("{} particles, {} bonds, {} angle springs; breaking along {:.4g},{:.4g},{:.4g}",
                       network.particle_count(), network.bonds().size(), network.angles().size(),
                       o.direction.x(), o.direction.y(), o.direction.z()));

  const qrl::FractureResult r = qrl::quasi_static_fracture(network, o);
  const long events = static_cast<long>(r.events.size());
  std::cout << fmt::format("Fracture by sequentially linear analysis, uniaxial {} along ({:.4g}, {:.4g}, {:.4g}), "
                           "break strain {:g}, route {}\n",
                           load, r.direction.x(), r.direction.y(), r.direction.z(), o.break_strain, qrl::to_string(r.route));
  std::cout << fmt::format("  strength (max stress along m)  {:.6g} at strain {:.6g}, after {} breaks\n",
                           r.strength, r.strain_at_peak, r.peak_event + 1);
  if (qrl::fracture_failed(r.stop_reason))
    std::cout << fmt::format("  breaks to failure              {} (stop: {}), {} rattlers pruned\n", events,
                             qrl::to_string(r.stop_reason), r.rattlers);
  else
    std::cout << fmt::format("  stopped after {} breaks ({}); not failed, {} rattlers pruned\n", events,
                             qrl::to_string(r.stop_reason), r.rattlers);
  std::cout << fmt::format("  modulus along m                {:.6g} -> {:.6g}\n", r.initial_modulus, r.final_modulus);
  std::cout << fmt::format("  time                           {:.3f} s set-up, {:.3f} s for the events ({:.3g} s each), "
                           "largest residual {:.2g}\n",
                           r.setup_seconds, r.event_seconds, events > 0 ? r.event_seconds / events : 0.0,
                           r.max_residual);

  if (!csv_file.empty())
    qrl::internal::write_file_atomically(csv_file, [&](std::ostream& out) { qrl::internal::write_fracture_events_csv(out, r); });
  if (!vtk_file.empty())
    qrl::internal::write_file_atomically(vtk_file, [&](std::ostream& out) { qrl::internal::write_broken_bonds_vtk(out, network, r); });
  if (!plot_file.empty())
    qrl::internal::plot_stress_strain_png(
        plot_file, r,
        fmt::format("qrl-fracture: {} particles, uniaxial {} along ({:.3g}, {:.3g}, {:.3g}), strength {:.4g}",
                    network.particle_count(), load, r.direction.x(), r.direction.y(), r.direction.z(), r.strength));
  if (!json_file.empty()) {
    const nlohmann::json j = qrl::internal::fracture_json(r, o, network, parameters, qrl::internal::peak_resident_mb());
    qrl::internal::write_file_atomically(json_file, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-fracture", run, argc, argv); }
