#include "stiffness/stiffness_bytes.hpp"

namespace qrl::internal {

namespace {

// One list of the fields for both directions: f(field) is out.put(field) or in.get(field).
template <class Result, class Field>
void each_field(Result& r, Field&& f) {
  auto& d = r.diagnostics;
  f(r.complete), f(r.paper.C11), f(r.paper.C12), f(r.paper.C44);
  f(d.relaxed), f(d.solver), f(d.stability), f(d.residual), f(d.rcond), f(d.min_eigenvalue_C);
  f(d.asymmetry), f(d.iterations), f(d.hessian_nonzeros), f(d.factor_nonzeros), f(d.factor_flops);
  f(d.xi_norm), f(d.error_estimate), f(d.solver_error), f(d.rounding_error), f(d.fallback);
  auto& t = r.timings;
  f(t.assemble), f(t.analyse), f(t.factorize), f(t.solve), f(t.born), f(t.total);
}

}  // namespace

void put(ByteWriter& out, const StiffnessResult& result) {
  out.put_doubles(result.C.data(), 36);
  each_field(result, [&](const auto& field) { out.put(field); });
}

void get(ByteReader& in, StiffnessResult& result) {
  in.get_doubles(result.C.data(), 36);
  each_field(result, [&](auto& field) { in.get(field); });
}

}  // namespace qrl::internal
