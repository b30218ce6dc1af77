// TEST-ONLY models with closed-form solutions, used by tests/test_odecore*.py to check the
// integrator, its dense output and the protocol machinery independently of the generated
// truss equations. They are not physical models and are not used by the toolkit's API.
#pragma once

#include <cmath>

namespace vmt::ode::testing {

// Harmonic oscillator y'' = -w^2 y, state (y, y'), p = (w). Solution y = A cos(w t) + B sin(w t).
struct Harmonic {
  static constexpr int N = 2, NP = 1;
  static void rhs(double, const double* y, const double* p, double* d) {
    d[0] = y[1];
    d[1] = -p[0] * p[0] * y[0];
  }
};

// Airy equation y'' = -t y (time-dependent), state (y, y'), no parameter used (NP = 1 dummy).
// Solution: combinations of Ai(-t), Bi(-t).
struct Airy {
  static constexpr int N = 2, NP = 1;
  static void rhs(double t, const double* y, const double*, double* d) {
    d[0] = y[1];
    d[1] = -t * y[0];
  }
};

// Finite-time blow-up y0' = y0^2 (y0(0) = 1 -> y0 = 1/(1 - t), singular at t = 1), y1' = 0:
// integrating past t = 1 must end in a step-size-underflow error, never in NaN.
struct Blowup {
  static constexpr int N = 2, NP = 1;
  static void rhs(double, const double* y, const double*, double* d) {
    d[0] = y[0] * y[0];
    d[1] = 0.0;
  }
};

// A protocol-shaped test model, states (psi_s, psi_a, dpsi_s, dpsi_a),
// p = (mu, w_s, w_a, F, W):
//   psi_s'' = -w_s^2 psi_s                   -> psi_s = psi_s(0) cos(w_s t) + ...
//   psi_a'' = -w_a^2 psi_a + F cos(W t)      -> a forced oscillator with a closed form
// mu (parameter 0, written by the protocol) does not enter the equations, so f(t) =
// b1 - b2 mu(t) + b3 psi_s(t)^2 is known in closed form too.
struct Forced {
  static constexpr int N = 4, NP = 5;
  static void rhs(double t, const double* y, const double* p, double* d) {
    d[0] = y[2];
    d[1] = y[3];
    d[2] = -p[1] * p[1] * y[0];
    d[3] = -p[2] * p[2] * y[1] + p[3] * std::cos(p[4] * t);
  }
  static void observe(const double* y, const double*, double* obs) {
    obs[0] = y[0];
    obs[1] = y[1];
    obs[2] = y[2];
    obs[3] = y[3];
  }
};

}  // namespace vmt::ode::testing
