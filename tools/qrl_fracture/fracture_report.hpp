#pragma once
// What qrl-fracture reports besides the event CSV: the JSON summary and the stress–strain plot.
#include <nlohmann/json.hpp>

#include <string>

#include "qrl/fracture.hpp"
#include "qrl/network.hpp"

namespace qrl::internal {

// strength, strain at peak, breaks to peak, breaks run, whether the specimen failed and the breaks
// to failure (null when it did not), the stop reason, the moduli before and
// after, rattlers, the model's choices (criterion, load, route), timings, and `parameters` (the
// lattice or the network file) as given.
nlohmann::json fracture_json(const FractureResult& result, const FractureOptions& options,
                             const Network& network, const nlohmann::json& parameters,
                             double peak_resident_mb);

// (strain_m, stress_m) of the events and their envelope as a PNG (gnuplot, app/gnuplot.hpp).
void plot_stress_strain_png(const std::string& path, const FractureResult& result, const std::string& title);

// Peak resident memory of this process so far, MiB (getrusage).
double peak_resident_mb();

}  // namespace qrl::internal
