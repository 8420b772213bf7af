#include "qrl/ensemble.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <mutex>

#include "common/text.hpp"
#include "stiffness/distributed_stiffness.hpp"
#include "studies/indexed_runs.hpp"
#include "studies/result_bytes.hpp"
#include "qrl/error.hpp"

namespace qrl {

namespace {

using internal::Clock;
using internal::seconds_since;

RealizationResult solve_one(const Network& network, const StaticOptions& options) {
  RealizationResult r;
  r.particles = network.particle_count();
  r.bonds = static_cast<long>(network.bonds().size());
  r.angles = static_cast<long>(network.angles().size());
  r.stiffness = static_stiffness(network, options);
  r.moduli = analyze(r.stiffness);
  return r;
}

// Throws E(message), marked Shared when `original` was (parallel/ranks.hpp).
template <class E>
[[noreturn]] void throw_like(const E& original, const std::string& message) {
  if (dynamic_cast<const internal::SharedAcrossRanks*>(&original)) throw internal::Shared<E>(message);
  throw E(message);
}

// Rethrows the exception with "realization r: " in front, keeping its type.
[[noreturn]] void rethrow_for(int realization, const std::exception_ptr& error) {
  const std::string where = "realization " + std::to_string(realization) + ": ";
  try {
    std::rethrow_exception(error);
  } catch (const InvalidInput& e) {
    throw_like(e, where + e.what());
  } catch (const UnstableLattice& e) {
    throw_like(e, where + e.what());
  } catch (const SolverFailure& e) {
    throw_like(e, where + e.what());
  } catch (const Interrupted& e) {
    throw_like(e, where + e.what());
  }
}

}  // namespace

void summarize(EnsembleResult& result) {
  result.names.clear();
  result.statistics.clear();
  result.stiffness_mean.setZero();
  if (result.realizations.empty()) return;
  for (const auto& r : result.realizations) result.stiffness_mean += r.stiffness.C;
  result.stiffness_mean /= static_cast<double>(result.realizations.size());
  const auto first = named_values(result.realizations.front().moduli);
  for (size_t k = 0; k < first.size(); ++k) {
    std::vector<double> samples;
    for (const auto& r : result.realizations) samples.push_back(named_values(r.moduli)[k].value);
    result.names.emplace_back(first[k].name);
    result.statistics.push_back(summarize(samples));
  }
}

void limit_solver_threads(int threads) {
  if (threads < 1)
    throw InvalidInput("threads = " + std::to_string(threads) + " is out of range: allowed is >= 1");
  omp_set_num_threads(threads);
}

EnsembleResult run_single(const Network& network, const StaticOptions& options) {
  const auto start = Clock::now();
  EnsembleResult result;
  result.realizations.push_back(solve_one(network, options));
  summarize(result);
  result.wall_seconds = seconds_since(start);
  return result;
}

namespace {

// The progress line of a realization done (`done` of `total`, counted in the order they end).
std::string realization_done(int r, int done, const EnsembleOptions& options, const Moduli& m,
                             const std::string& where) {
  return "realization " + std::to_string(r) + " done (" + std::to_string(done) + "/" +
         std::to_string(options.realizations) + where + "): eta " + std::to_string(m.eta) + ", nu " +
         std::to_string(m.nu);
}

// --solver petsc: the realizations one after another, each lattice across all the ranks.
void run_across_ranks(const EnsembleOptions& options, EnsembleResult& result) {
  limit_solver_threads(options.threads > 0 ? options.threads : internal::cores_per_rank());
  const int cells = options.lattice.cells;
  for (int r = 0; r < options.realizations; ++r) {
    RealizationResult& one = result.realizations[static_cast<size_t>(r)];
    internal::SpringCounts springs;
    try {
      one.stiffness = internal::distributed_static_stiffness(options.lattice, r, options.solver, &springs);
    } catch (...) {
      rethrow_for(r, std::current_exception());
    }
    one.index = r;
    one.particles = 4 * cells * cells * cells;  // the FCC sites
    one.bonds = springs.bonds, one.angles = springs.angles;
    one.moduli = analyze(one.stiffness);
    if (options.progress)
      options.progress(realization_done(r, r + 1, options, one.moduli,
                                        ", across " + std::to_string(internal::rank_count()) + " ranks"));
  }
}

// Every other solver: each realization whole on one worker thread, the realizations spread over
// the threads and the MPI ranks.
void run_spread(const EnsembleOptions& options, EnsembleResult& result) {
  std::mutex progress_mutex;
  int done = 0;
  auto pack = [&](int r, internal::ByteWriter& out) { internal::put(out, result.realizations[static_cast<size_t>(r)]); };
  auto unpack = [&](int r, internal::ByteReader& in) { internal::get(in, result.realizations[static_cast<size_t>(r)]); };
  const auto errors = internal::run_indexed_over_ranks(options.realizations, options.threads, [&](int r) {
    auto t = Clock::now();
    const auto sites = quasi_random_sites(options.lattice, r, options.solver.interrupt);
    const double generate = seconds_since(t);
    t = Clock::now();
    const Network network = connect_springs(lattice_box(options.lattice), sites, spring_rules(options.lattice),
                                            options.solver.interrupt);
    const double springs = seconds_since(t);
    RealizationResult one = solve_one(network, options.solver);
    one.index = r;
    one.generate_seconds = generate;
    one.springs_seconds = springs;
    result.realizations[static_cast<size_t>(r)] = std::move(one);
    if (options.progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      options.progress(realization_done(r, done, options, result.realizations[static_cast<size_t>(r)].moduli, ""));
    }
  }, pack, unpack);
  for (int r = 0; r < options.realizations; ++r)
    if (errors[static_cast<size_t>(r)]) rethrow_for(r, errors[static_cast<size_t>(r)]);
}

}  // namespace

bool EnsembleOptions::is_valid(std::string* why) const {
  auto refuse = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  std::string reason;
  if (!lattice.is_valid(&reason)) return refuse(reason);
  if (realizations < 1)
    return refuse("realizations = " + std::to_string(realizations) + " is out of range: allowed is an integer >= 1");
  if (threads < 0)
    return refuse("threads = " + std::to_string(threads) + " is out of range: allowed is >= 0 (0: all cores)");
  return solver.is_valid(why);
}

EnsembleResult run_ensemble(const EnsembleOptions& options) {
  const auto start = Clock::now();
  std::string why;
  if (!options.is_valid(&why)) throw InvalidInput(why);
  EnsembleResult result;
  result.realizations.resize(static_cast<size_t>(options.realizations));
  if (options.solver.solver == LinearSolver::petsc)
    run_across_ranks(options, result);
  else
    run_spread(options, result);
  summarize(result);
  result.wall_seconds = seconds_since(start);
  return result;
}

}  // namespace qrl
