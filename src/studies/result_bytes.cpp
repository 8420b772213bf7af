#include "studies/result_bytes.hpp"

namespace qrl::internal {

namespace {

// One list of the fields for both directions: f(field) is out.put(field) or in.get(field).
template <class Realization, class Field>
void each_realization_field(Realization& r, Field&& f) {
  f(r.index), f(r.particles), f(r.bonds), f(r.angles), f(r.generate_seconds), f(r.springs_seconds);
}

template <class Run, class Field>
void each_run_field(Run& r, Field&& f) {
  f(r.direction), f(r.realization), f(r.strength), f(r.strain_at_peak), f(r.initial_modulus);
  f(r.breaks_to_peak), f(r.breaks), f(r.failed), f(r.breaks_to_failure), f(r.rattlers), f(r.stop_reason);
  f(r.seconds);
}

}  // namespace

void put(ByteWriter& out, const RealizationResult& result) {
  each_realization_field(result, [&](const auto& field) { out.put(field); });
  put(out, result.stiffness);
}

void get(ByteReader& in, RealizationResult& result) {
  each_realization_field(result, [&](auto& field) { in.get(field); });
  get(in, result.stiffness);
  result.moduli = analyze(result.stiffness);
}

void put(ByteWriter& out, const StrengthRun& run) {
  each_run_field(run, [&](const auto& field) { out.put(field); });
}

void get(ByteReader& in, StrengthRun& run) {
  each_run_field(run, [&](auto& field) { in.get(field); });
}

}  // namespace qrl::internal
