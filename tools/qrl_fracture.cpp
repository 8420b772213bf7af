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
#include "qrl_fracture/fracture_report.hpp"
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

// What the command line gives.
struct Command {
  qrl::QrlParameters lattice;
  qrl::FractureOptions o;
  qrl::internal::NumberOptions numbers;
  std::string network_file, direction_text = "1,0,0", load = "stress", route = "auto", stop_at = "failure";
  std::string csv_file, plot_file, vtk_file, json_file;
  int realization = 0;
  int max_breaks = static_cast<int>(qrl::FractureOptions().max_breaks);
  bool quiet = false;
};

void add_options(CLI::App& app, Command& c) {
  c.lattice.cells = 10;
  qrl::internal::add_lattice_options(app, c.numbers, c.lattice);
  c.numbers.add_uint64(app, "--seed", c.lattice.seed, "random seed; realization r uses (seed, r)", true);
  c.numbers.add_int(app, "--realization", c.realization, "which realization of the seed to break", 0, 1000000, true);
  app.add_option("--network", c.network_file, "read the network from FILE (qrl-network v1) instead of generating one");
  app.add_option("--direction", c.direction_text, "load direction m as x,y,z (normalised)")->capture_default_str();
  qrl::internal::add_fracture_criterion_options(app, c.numbers, c.o, c.load);
  c.numbers.add_int(app, "--max-breaks", c.max_breaks, "stop after this many breaks", 1, INT_MAX, false);
  qrl::internal::add_stop_at_option(app, c.stop_at);
  app.add_option("--route", c.route,
                 "auto (= update), update (rank-one updates of the response and of CHOLMOD's "
                 "factor) or refactorize (a new factorisation per removed spring: the reference)")
      ->check(CLI::IsMember(qrl::names_of<qrl::FractureRoute>()))
      ->capture_default_str();
  app.add_option("--csv", c.csv_file, "write the events to FILE (CSV: event,bond,i,j,load,strain_m,stress_m,modulus,...)");
  app.add_option("--plot", c.plot_file, "write the stress-strain curve of the events to FILE (PNG)");
  app.add_option("--vtk", c.vtk_file, "write the broken bonds to FILE (legacy VTK, for ParaView)");
  app.add_option("--json", c.json_file, "write the summary to FILE (JSON)");
  app.add_flag("-q,--quiet", c.quiet, "no progress on stderr");
}

// The fracture options from the command line, checked (FractureOptions::is_valid).
void settle_options(Command& c) {
  const auto parts = qrl::internal::split_list(c.direction_text, ',');
  if (parts.size() != 3) throw qrl::InvalidInput("--direction '" + c.direction_text + "': expected three numbers x,y,z");
  for (int d = 0; d < 3; ++d)
    c.o.direction(d) = qrl::internal::parse_real("--direction", parts[static_cast<size_t>(d)], "finite numbers, not all 0");
  c.o.max_breaks = c.max_breaks;
  qrl::from_string(c.load, &c.o.load);  // names checked by CLI11
  qrl::from_string(c.route, &c.o.route);
  qrl::from_string(c.stop_at, &c.o.stop_rule);
  std::string why;
  if (!c.o.is_valid(&why)) throw qrl::InvalidInput("--" + why);
}

// The network to break (read or generated) and the parameters the JSON records; its
// memory is checked first (before generating, and then from CHOLMOD's analysis of the network).
qrl::Network network_of(const CLI::App& app, Command& c, nlohmann::json* parameters) {
  qrl::Network network;
  auto& lattice = c.lattice;
  if (!c.network_file.empty()) {
    network = qrl::internal::read_network_to_solve(c.network_file);
    *parameters = {{"network", c.network_file}};
  } else {
    qrl::internal::settle_default_lmin(lattice, app.count("--lmin") > 0, lattice.a_cut, lattice.c_phi0 != 0);
    qrl::validate(lattice);
    qrl::internal::require_memory(qrl::internal::fracture_memory_case(lattice, 1, 1),
                                  "N = " + std::to_string(lattice.cells));
    network = qrl::make_quasi_random_network(lattice, c.realization);
    *parameters = {{"cells", lattice.cells}, {"kdev", lattice.kdev},   {"acut", lattice.a_cut},
                   {"cL", lattice.c_L},      {"d", lattice.d},         {"cphi0", lattice.c_phi0},
                   {"lmin", lattice.L_min},  {"seed", lattice.seed},   {"realization", c.realization}};
  }
  qrl::internal::require_memory(
      qrl::internal::network_memory_case(network, qrl::StiffnessMethod::static_response, {}, 1, true), "the network");
  return network;
}

void print_summary(const Command& c, const qrl::FractureResult& r) {
  const long events = static_cast<long>(r.events.size());
  std::cout << fmt::format("Fracture by sequentially linear analysis, uniaxial {} along ({:.4g}, {:.4g}, {:.4g}), "
                           "break strain {:g}, route {}\n",
                           c.load, r.direction.x(), r.direction.y(), r.direction.z(), c.o.break_strain,
                           qrl::to_string(r.route));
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
}

void write_outputs(const Command& c, const qrl::Network& network, const qrl::FractureResult& r,
                   const nlohmann::json& parameters) {
  if (!c.csv_file.empty())
    qrl::internal::write_file_atomically(c.csv_file, [&](std::ostream& out) { qrl::internal::write_fracture_events_csv(out, r); });
  if (!c.vtk_file.empty())
    qrl::internal::write_file_atomically(c.vtk_file, [&](std::ostream& out) { qrl::internal::write_broken_bonds_vtk(out, network, r); });
  if (!c.plot_file.empty())
    qrl::internal::plot_stress_strain_png(
        c.plot_file, r,
        fmt::format("qrl-fracture: {} particles, uniaxial {} along ({:.3g}, {:.3g}, {:.3g}), strength {:.4g}",
                    network.particle_count(), c.load, r.direction.x(), r.direction.y(), r.direction.z(), r.strength));
  if (!c.json_file.empty()) {
    const nlohmann::json j = qrl::internal::fracture_json(r, c.o, network, parameters, qrl::internal::peak_resident_mb());
    qrl::internal::write_file_atomically(c.json_file, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
}

int run(int argc, char** argv) {
  Command c;
  CLI::App app{"qrl-fracture: quasi-static brittle fracture of a quasi-random lattice (or any "
               "periodic spring network) by sequentially linear analysis.\nLoaded monotonically "
               "along --direction m (uniaxial stress, or uniaxial strain with --load strain); the "
               "bond whose elongation strain (r - r0)/r0 first reaches --break-strain breaks "
               "(compression never breaks a bond; its angle springs go with it), and the damaged "
               "network is loaded again, until the modulus along m falls below --stop-fraction of "
               "its initial value (or, with --stop-at peak, once the peak stress is behind). Each state is the exact relaxed linear response; breaks are "
               "rank-one updates of it (--route)."};
  app.set_help_flag("-h,--help", "Print this help and exit");
  add_options(app, c);
  if (const auto stop = qrl::internal::parse_and_check(app, argc, argv, "qrl-fracture", qrl::internal::kSeeHelpRanges,
                                                       {"--network"}, {"--csv", "--plot", "--vtk", "--json"}, c.numbers))
    return *stop;
  if (!c.network_file.empty() && !c.numbers.given_generator_options().empty())
    throw qrl::InvalidInput("--network conflicts with " + c.numbers.given_generator_options() +
                            ": those options generate a lattice");
  settle_options(c);
  const bool quiet = c.quiet;
  auto progress = [quiet](const std::string& line) {
    if (!quiet) std::cerr << "qrl-fracture: " << line << std::endl;
  };
  c.o.progress = progress;
  nlohmann::json parameters;
  const qrl::Network network = network_of(app, c, &parameters);
  progress(fmt::format("{} particles, {} bonds, {} angle springs; breaking along {:.4g},{:.4g},{:.4g}",
                       network.particle_count(), network.bonds().size(), network.angles().size(),
                       c.o.direction.x(), c.o.direction.y(), c.o.direction.z()));
  const qrl::FractureResult r = qrl::quasi_static_fracture(network, c.o);
  print_summary(c, r);
  write_outputs(c, network, r, parameters);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-fracture", run, argc, argv); }
