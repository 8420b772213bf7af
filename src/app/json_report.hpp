#pragma once
// The JSON result of conventions §6.
#include <nlohmann/json.hpp>
#include <string>

#include "qrl/ensemble.hpp"

namespace qrl::internal {

// parameters: everything that defines the run (the CLI fills it); method: "static", ...
nlohmann::json ensemble_json(const nlohmann::json& parameters, const std::string& method,
                             const EnsembleResult& result);

nlohmann::json matrix_json(const Matrix6d& m);

}  // namespace qrl::internal
