// Brent's root finder (R. P. Brent, "Algorithms for Minimization without Derivatives", 1973,
// ch. 4, procedure zero): bisection safeguarding secant / inverse quadratic interpolation.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace vmt::ode {

enum class RootStatus {
  converged,
  max_iterations,  // the bracket was not reduced to the tolerance within max_iter evaluations
  not_finite,      // g returned a non-finite value (the bracket is lost)
};

// Outcome of brent_root: the root if converged, else the last iterate (not a root).
struct [[nodiscard]] RootResult {
  double x = 0.0;
  int iterations = 0;  // evaluations of g
  RootStatus status = RootStatus::converged;
  bool converged() const { return status == RootStatus::converged; }
};

// Root of g on [a, b] with g(a) * g(b) <= 0 (fa = g(a), fb = g(b) given), to
// |error| <= 4 eps |x| + xtol; status says whether it got there.
template <class G>
RootResult brent_root(G&& g, double a, double b, double fa, double fb, double xtol = 0.0,
                      int max_iter = 200) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  if (!std::isfinite(fa) || !std::isfinite(fb)) return {b, 0, RootStatus::not_finite};
  if (fa == 0.0) return {a, 0, RootStatus::converged};
  if (fb == 0.0) return {b, 0, RootStatus::converged};
  double c = a, fc = fa, d = b - a, e = d;
  for (int it = 0; it < max_iter; ++it) {
    if ((fb > 0.0) == (fc > 0.0)) {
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
    const double tol = 2.0 * eps * std::abs(b) + 0.5 * xtol;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0.0) return {b, it, RootStatus::converged};
    if (std::abs(e) < tol || std::abs(fa) <= std::abs(fb)) {
      d = e = m;  // bisection
    } else {
      double p, q, s = fb / fa;
      if (a == c) {  // secant
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {  // inverse quadratic interpolation
        const double qq = fa / fc, r = fb / fc;
        p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
        q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q;
      else p = -p;
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = e = m;
      }
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol ? d : (m > 0.0 ? tol : -tol);
    fb = g(b);
    if (!std::isfinite(fb)) return {b, it + 1, RootStatus::not_finite};
  }
  return {b, max_iter, RootStatus::max_iterations};
}

}  // namespace vmt::ode
