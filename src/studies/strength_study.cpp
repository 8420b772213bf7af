#include "studies/strength_study.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <random>

#include "common/text.hpp"
#include "studies/indexed_runs.hpp"
#include "studies/result_bytes.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

double spread_max_over_min(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end()) / *std::min_element(v.begin(), v.end());
}

double spread_cv(const std::vector<double>& v) {
  const Statistic s = summarize(v);
  return s.mean != 0 ? s.std / s.mean : 0.0;
}

}  // namespace

std::vector<StrengthDirection> strength_directions(int random, std::uint64_t seed) {
  std::vector<StrengthDirection> out = {
      {"100", {1, 0, 0}},  {"010", {0, 1, 0}},   {"001", {0, 0, 1}},   {"110", {1, 1, 0}},
      {"1-10", {1, -1, 0}}, {"101", {1, 0, 1}},  {"10-1", {1, 0, -1}}, {"011", {0, 1, 1}},
      {"01-1", {0, 1, -1}}, {"111", {1, 1, 1}},  {"11-1", {1, 1, -1}}, {"1-11", {1, -1, 1}},
      {"-111", {-1, 1, 1}}};
  std::mt19937_64 engine(seed);
  auto uniform = [&engine] { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };
  for (int k = 0; k < random; ++k) {
    const double z = 1 - 2 * uniform(), phi = 2 * M_PI * uniform(), r = std::sqrt(std::max(0.0, 1 - z * z));
    out.push_back({"random " + std::to_string(k + 1), {r * std::cos(phi), r * std::sin(phi), z}});
  }
  for (auto& d : out) d.m.normalize();
  return out;
}

StrengthStudy run_strength_study(const StrengthOptions& options) {
  const auto start = Clock::now();
  validate(options.lattice);
  if (options.realizations < 1)
    throw InvalidInput("realizations = " + std::to_string(options.realizations) + " is out of range: allowed is >= 1");
  if (options.random_directions < 0)
    throw InvalidInput("random_directions = " + std::to_string(options.random_directions) +
                       " is out of range: allowed is >= 0");
  std::string why;
  if (!options.fracture.is_valid(&why)) throw InvalidInput(why);

  StrengthStudy study;
  study.options = options;
  study.directions = strength_directions(options.random_directions, options.direction_seed);
  const int D = static_cast<int>(study.directions.size()), R = options.realizations;
  std::vector<Network> networks(static_cast<size_t>(R));
  for (int r = 0; r < R; ++r)
    networks[static_cast<size_t>(r)] = make_quasi_random_network(options.lattice, r, options.fracture.interrupt);

  study.runs.resize(static_cast<size_t>(D * R));
  std::mutex progress_mutex;
  int done = 0;
  auto pack = [&](int k, ByteWriter& out) { put(out, study.runs[static_cast<size_t>(k)]); };
  auto unpack = [&](int k, ByteReader& in) { get(in, study.runs[static_cast<size_t>(k)]); };
  const auto errors = run_indexed_over_ranks(D * R, options.threads, [&](int k) {
    const int d = k / R, r = k % R;
    FractureOptions o = options.fracture;
    o.direction = study.directions[static_cast<size_t>(d)].m;
    o.progress = nullptr;
    const FractureResult f = quasi_static_fracture(networks[static_cast<size_t>(r)], o);
    StrengthRun& run = study.runs[static_cast<size_t>(k)];
    run.direction = d, run.realization = r, run.strength = f.strength;
    run.strain_at_peak = f.strain_at_peak, run.initial_modulus = f.initial_modulus;
    run.breaks_to_peak = f.peak_event + 1, run.breaks = static_cast<long>(f.events.size());
    run.failed = fracture_failed(f.stop_reason), run.breaks_to_failure = run.failed ? run.breaks : -1;
    run.rattlers = f.rattlers, run.stop_reason = f.stop_reason, run.seconds = f.wall_seconds;
    if (options.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      options.progress("direction " + study.directions[static_cast<size_t>(d)].label + ", realization " +
                       std::to_string(r) + ": strength " + significant(f.strength, 5) + " after " +
                       std::to_string(run.breaks_to_peak) + " breaks (" + std::to_string(done) + "/" +
                       std::to_string(D * R) + ")");
    }
  }, pack, unpack);
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  std::vector<double> means;
  for (int d = 0; d < D; ++d) {
    std::vector<double> strength, modulus;
    for (int r = 0; r < R; ++r) {
      strength.push_back(study.runs[static_cast<size_t>(d * R + r)].strength);
      modulus.push_back(study.runs[static_cast<size_t>(d * R + r)].initial_modulus);
    }
    study.by_direction.push_back(summarize(strength));
    study.modulus_by_direction.push_back(summarize(modulus));
    means.push_back(study.by_direction.back().mean);
  }
  study.max_over_min = spread_max_over_min(means);
  study.cv = spread_cv(means);
  std::vector<double> ratios, cvs;
  for (int r = 0; r < R; ++r) {
    std::vector<double> one;
    for (int d = 0; d < D; ++d) one.push_back(study.runs[static_cast<size_t>(d * R + r)].strength);
    ratios.push_back(spread_max_over_min(one));
    cvs.push_back(spread_cv(one));
  }
  study.realization_max_over_min = summarize(ratios);
  study.realization_cv = summarize(cvs);
  study.wall_seconds = seconds_since(start);
  return study;
}

}  // namespace qrl::internal
