#include "app/json_report.hpp"

#include <cmath>

#include "app/table.hpp"
#include "parallel/ranks.hpp"

namespace qrl::internal {

namespace {

// JSON has no NaN or infinity: such values are written as null.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json diagnostics_json(const StiffnessDiagnostics& d) {
  return {{"relaxed", d.relaxed},
          {"solver", d.solver},
          {"stability", to_string(d.stability)},
          {"residual", number(d.residual)},
          {"rcond", number(d.rcond)},
          {"min_eigenvalue_C", number(d.min_eigenvalue_C)},
          {"max_asymmetry", number(d.asymmetry)},
          {"iterations", d.iterations},
          {"hessian_nonzeros", d.hessian_nonzeros},
          {"factor_nonzeros", d.factor_nonzeros},
          {"factor_flops", number(d.factor_flops)},
          {"xi_norm", number(d.xi_norm)},
          {"error_estimate", number(d.error_estimate)},
          {"solver_error", number(d.solver_error)},
          {"rounding_error", number(d.rounding_error)},
          {"fallback", d.fallback}};
}

}  // namespace

nlohmann::json matrix_json(const Matrix6d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < 6; ++j) row.push_back(number(m(i, j)));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json ensemble_json(const nlohmann::json& parameters, const std::string& method,
                             const EnsembleResult& result) {
  nlohmann::json out;
  out["parameters"] = parameters;
  out["method"] = method;
  out["ranks"] = rank_count();  // the MPI ranks the run was spread over (issue 17); 1 without MPI
  out["constants"] = constants_definition(result);
  nlohmann::json realizations = nlohmann::json::array();
  StiffnessTimings sum;
  double generate = 0, springs = 0, particles = 0, bonds = 0, angles = 0;
  for (const auto& r : result.realizations) {
    nlohmann::json one;
    one["index"] = r.index;
    one["stiffness"] = matrix_json(r.stiffness.C);
    for (const auto& v : named_values(r.moduli)) one[v.name] = number(v.value);
    one["diagnostics"] = diagnostics_json(r.stiffness.diagnostics);
    one["counts"] = {{"particles", r.particles}, {"bonds", r.bonds}, {"angles", r.angles}};
    const auto& t = r.stiffness.timings;
    one["timings_s"] = {{"generate", r.generate_seconds}, {"springs", r.springs_seconds},
                        {"assemble", t.assemble},         {"analyse", t.analyse},
                        {"factorize", t.factorize},       {"solve", t.solve},
                        {"born", t.born},                 {"stiffness_total", t.total}};
    realizations.push_back(one);
    generate += r.generate_seconds;
    springs += r.springs_seconds;
    sum.assemble += t.assemble;
    sum.analyse += t.analyse;
    sum.factorize += t.factorize;
    sum.solve += t.solve;
    sum.born += t.born;
    particles += r.particles;
    bonds += static_cast<double>(r.bonds);
    angles += static_cast<double>(r.angles);
  }
  out["realizations"] = realizations;
  nlohmann::json mean, std_dev, sem;
  for (size_t k = 0; k < result.names.size(); ++k) {
    mean[result.names[k]] = number(result.statistics[k].mean);
    std_dev[result.names[k]] = number(result.statistics[k].std);
    sem[result.names[k]] = number(result.statistics[k].sem);
  }
  out["mean"] = mean;
  out["std"] = std_dev;
  out["sem"] = sem;
  out["stiffness_mean"] = matrix_json(result.stiffness_mean);
  // Stage times are summed over realizations (they may have run in parallel); total is wall time.
  out["timings_s"] = {{"generate", generate}, {"springs", springs},   {"assemble", sum.assemble},
                      {"analyse", sum.analyse}, {"factorize", sum.factorize},
                      {"solve", sum.solve},     {"born", sum.born},   {"total", result.wall_seconds}};
  const double n = std::max<double>(1.0, static_cast<double>(result.realizations.size()));
  // Counts are means over realizations (exact integers for a single network).
  out["counts"] = {{"particles", particles / n}, {"bonds", bonds / n}, {"angles", angles / n}};
  return out;
}

}  // namespace qrl::internal
