#include "elasticity/root_finding.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "common/text.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

std::string text(double v) { return significant(v, 10); }

// A bracket with finite ends and values of opposite signs, and valid options, or InvalidInput.
void check_bracket(double a, double b, double fa, double fb, const RootOptions& options) {
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(fa) || !std::isfinite(fb))
    throw InvalidInput("root finder: the bracket [" + text(a) + ", " + text(b) +
                       "] and its function values (" + text(fa) + ", " + text(fb) +
                       ") must be finite");
  if ((fa > 0 && fb > 0) || (fa < 0 && fb < 0))
    throw InvalidInput("root finder: no sign change in [" + text(a) + ", " + text(b) +
                       "]: f = " + text(fa) + " and " + text(fb));
  if (!(options.x_tolerance >= 0) || !(options.f_tolerance >= 0) || options.max_evaluations < 0)
    throw InvalidInput("root finder: tolerances must be >= 0 and max_evaluations >= 0");
}

// Brent's choice of the next step d (e: the step before): interpolation — secant if a == c, else
// inverse quadratic — where it is safe and shrinks fast enough, else bisection (d = e = m).
void choose_step(double a, double b, double c, double fa, double fb, double fc, double m, double tol,
                 double& d, double& e) {
  if (!(std::abs(e) >= tol && std::abs(fa) > std::abs(fb))) {
    d = m;
    e = m;
    return;
  }
  double p, q;
  const double s = fb / fa;
  if (a == c) {
    p = 2.0 * m * s;
    q = 1.0 - s;
  } else {
    const double qa = fa / fc, r = fb / fc;
    p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
    q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
  }
  if (p > 0)
    q = -q;
  else
    p = -p;
  if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
    e = d;
    d = p / q;
  } else {
    d = m;
    e = m;
  }
}

}  // namespace

RootResult brent_root(const std::function<double(double)>& f, double a, double b, double fa,
                      double fb, const RootOptions& options) {
  check_bracket(a, b, fa, fb, options);

  RootResult result;
  const double eps = std::numeric_limits<double>::epsilon();
  auto finish = [&](double x, double fx, double other, bool converged) {
    result.x = x;
    result.f = fx;
    result.lower = std::min(x, other);
    result.upper = std::max(x, other);
    result.converged = converged;
    return result;
  };
  if (std::abs(fa) <= options.f_tolerance || fa == 0) return finish(a, fa, a, true);
  if (std::abs(fb) <= options.f_tolerance || fb == 0) return finish(b, fb, b, true);

  // Brent's zeroin: b is the best estimate, a the previous one, c the bracket partner of b.
  double c = a, fc = fa;
  double d = b - a, e = d;
  for (;;) {
    if ((fb > 0 && fc > 0) || (fb < 0 && fc < 0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol = 2.0 * eps * std::abs(b) + options.x_tolerance;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0 || std::abs(fb) <= options.f_tolerance)
      return finish(b, fb, c, true);
    if (result.evaluations >= options.max_evaluations) return finish(b, fb, c, false);

    choose_step(a, b, c, fa, fb, fc, m, tol, d, e);
    a = b;
    fa = fb;
    b += std::abs(d) > tol ? d : (m > 0 ? tol : -tol);
    fb = f(b);
    ++result.evaluations;
    if (!std::isfinite(fb))
      throw SolverFailure("root finder: the function is not finite at x = " + text(b));
  }
}

RootResult brent_root(const std::function<double(double)>& f, double a, double b,
                      const RootOptions& options) {
  const double fa = f(a);
  const double fb = f(b);
  RootResult r = brent_root(f, a, b, fa, fb, options);
  r.evaluations += 2;
  return r;
}

MinimumResult golden_minimum(const std::function<double(double)>& f, double a, double b,
                             double x_tolerance) {
  if (!std::isfinite(a) || !std::isfinite(b) || !(x_tolerance > 0))
    throw InvalidInput("golden_minimum: the interval must be finite and the tolerance > 0");
  if (a > b) std::swap(a, b);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);  // 0.618...
  MinimumResult best;
  auto eval = [&](double x) {
    const double v = f(x);
    ++best.evaluations;
    if (!std::isfinite(v)) throw SolverFailure("golden_minimum: the function is not finite at x = " + text(x));
    if (best.evaluations == 1 || v < best.f) {
      best.x = x;
      best.f = v;
    }
    return v;
  };
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = eval(c), fd = eval(d);
  while (b - a > x_tolerance) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = eval(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = eval(d);
    }
  }
  return best;
}

}  // namespace qrl::internal
