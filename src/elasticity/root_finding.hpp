#pragma once
// A bracketing root finder for expensive, deterministic scalar functions (each evaluation of the
// calibration is a static solve over all realizations): Brent's method (inverse quadratic
// interpolation and secant steps, safeguarded by bisection; Brent 1973, "zeroin"). It keeps a
// bracket [a, b] with f(a)·f(b) ≤ 0 at every step, so it converges for any continuous f (and to
// a jump location for a step function), in at most about (log2((b − a)/x_tolerance))² steps and
// usually in a handful.
#include <functional>

namespace qrl::internal {

struct RootOptions {
  double x_tolerance = 1e-10;   // stop when the bracket is narrower than 2·(x_tolerance + 4ε|x|)
  double f_tolerance = 0.0;     // ... or when |f(x)| ≤ f_tolerance (0: only an exact zero)
  int max_evaluations = 100;    // evaluations of f inside the bracket (the two ends not counted)
};

struct RootResult {
  double x = 0;        // the best estimate: the bracket end with the smaller |f|
  double f = 0;        // f(x)
  double lower = 0, upper = 0;  // the final bracket (lower ≤ x ≤ upper), f changes sign in it
  int evaluations = 0;  // evaluations of f made by brent_root (the given ends not counted)
  bool converged = false;  // a tolerance was met (false: max_evaluations ran out)
};

// Finds x in [a, b] with f(x) = 0, given fa = f(a) and fb = f(b) (evaluated by the caller, who
// usually needs them anyway to decide that a root is there). Throws qrl::InvalidInput if fa and
// fb have the same sign (no bracket), or if a, b, fa, fb are not finite. A non-finite f(x)
// inside the bracket throws qrl::SolverFailure. Exceptions thrown by f propagate.
RootResult brent_root(const std::function<double(double)>& f, double a, double b, double fa,
                      double fb, const RootOptions& options = {});

// The same, evaluating f(a) and f(b) itself (counted in evaluations).
RootResult brent_root(const std::function<double(double)>& f, double a, double b,
                      const RootOptions& options = {});

// Golden-section search for a minimum of f on [a, b] (f unimodal there; otherwise a local
// minimum), until the bracket is narrower than x_tolerance. Returns the best point evaluated.
struct MinimumResult {
  double x = 0, f = 0;
  int evaluations = 0;
};
MinimumResult golden_minimum(const std::function<double(double)>& f, double a, double b,
                             double x_tolerance);

}  // namespace qrl::internal
