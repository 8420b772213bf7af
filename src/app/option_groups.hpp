#pragma once
// Options that several tools declare alike, each declared here once so that their help, default
// display and allowed range read the same in every tool that has them. A tool adds them where they
// stand in its --help (CLI11 lists options in the order they are added).
#include <CLI/CLI.hpp>
#include <string>

#include "app/cli_numbers.hpp"
#include "qrl/fracture.hpp"
#include "qrl/lattice.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::internal {

// --cells, --kdev, --acut of a generated lattice (generator options: refused with --network).
// A real option whose range and help text are the library's (qrl::allowed).
void add_ranged_option(CLI::App& app, NumberOptions& numbers, const std::string& flag, double& target,
                       const std::string& what, const RealRange& range, bool generator = true);
// Every lattice option: size (--cells, --kdev, --acut), scale (--cL, --d), --cphi0 and --lmin.
void add_lattice_options(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice);
void add_lattice_size_options(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice);
// --cL and --d, the stiffness and length scales of a generated lattice (generator options), in the
// range the generator allows (its cell lists square lengths).
void add_lattice_scale_options(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice);
// --cphi0, the angular stiffness of a generated lattice (a generator option).
void add_cphi0_option(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice);
// --lmin, the lower bound of the angle-spring triangles (a generator option).
void add_lmin_option(CLI::App& app, NumberOptions& numbers, QrlParameters& lattice);
// --load, --break-strain and --stop-fraction of a fracture run (qrl/fracture.hpp); `load` takes
// the name ("stress" or "strain", checked by CLI11) for qrl::from_string.
void add_fracture_criterion_options(CLI::App& app, NumberOptions& numbers, FractureOptions& fracture,
                                    std::string& load);
// --stop-at failure|peak (qrl::FractureStopRule); `stop_at` takes the name, checked by CLI11,
// for qrl::from_string, and its initial value is the tool's default.
void add_stop_at_option(CLI::App& app, std::string& stop_at);
// --threads: threads in all (0: all cores).
void add_threads_option(CLI::App& app, NumberOptions& numbers, int& threads);
// --cg-tol: CG's relative residual tolerance, with the accuracy it promises.
void add_cg_tol_option(CLI::App& app, NumberOptions& numbers, StaticOptions& solver);
// --solver: auto, cholmod, cg or petsc.
void add_solver_option(CLI::App& app, std::string& solver_name);

}  // namespace qrl::internal
