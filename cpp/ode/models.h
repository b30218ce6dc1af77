// The models the compiled integrator can run, adapting the generated right-hand sides
// (cpp/generated/<model>.h, written by truss.codegen) to the interface of protocol.h.
//
// Reduced models ("linear", "quartic"): states (psi_s, psi_a, dpsi_s, dpsi_a), derivatives with
// respect to natural time; parameters (mu, dalpha, beta, l0c).
// The three generated models are always compiled in: a missing header is a build error
// (CMakeLists.txt names it); regenerate cpp/generated/*.h with `python -m truss.codegen`.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "generated/exact.h"
#include "generated/linear.h"
#include "generated/quartic.h"
#include "test_models.h"

namespace vmt::ode {

// Reduced model: the observables are the states themselves.
struct ReducedObserve {
  static void observe(const double* y, const double*, double* obs) {
    obs[0] = y[0];
    obs[1] = y[1];
    obs[2] = y[2];
    obs[3] = y[3];
  }
};

struct Linear : ReducedObserve {
  static constexpr int N = gen::linear::nstate, NP = gen::linear::nparam;
  static_assert(N == 4, "the linear model must have the states (psi_s, psi_a, dpsi_s, dpsi_a)");
  static void rhs(double t, const double* y, const double* p, double* d) {
    gen::linear::rhs(t, y, p, d);
  }
};

struct Quartic : ReducedObserve {
  static constexpr int N = gen::quartic::nstate, NP = gen::quartic::nparam;
  static_assert(N == 4, "the quartic model must have the states (psi_s, psi_a, dpsi_s, dpsi_a)");
  static void rhs(double t, const double* y, const double* p, double* d) {
    gen::quartic::rhs(t, y, p, d);
  }
};

// Exact finite-alpha truss in the masses' coordinates (x_l, y_l, x_r, y_r and their rates, in
// units of l0, natural time); parameters (mu, dalpha, alpha, beta, l0c). The observables mirror
// truss._generated.exact.to_reduced (tested against it): theta = atan2(y, x) for each side
// spring, psi_S = (theta_L + theta_R)/(2 alpha), psi_A = (theta_L - theta_R)/alpha, and their
// time derivatives d theta/dt = (x dy/dt - y dx/dt)/(x^2 + y^2).
struct Exact {
  static constexpr int N = gen::exact::nstate, NP = gen::exact::nparam;
  static_assert(N == 8 && NP == 5, "exact model: 8 states, parameters (mu, dalpha, alpha, ...)");
  static void rhs(double t, const double* y, const double* p, double* d) {
    gen::exact::rhs(t, y, p, d);
  }
  static void observe(const double* y, const double* p, double* obs) {
    const double alpha = p[2];
    const double th_l = std::atan2(y[1], y[0]), th_r = std::atan2(y[3], y[2]);
    const double dth_l = (y[0] * y[5] - y[1] * y[4]) / (y[0] * y[0] + y[1] * y[1]);
    const double dth_r = (y[2] * y[7] - y[3] * y[6]) / (y[2] * y[2] + y[3] * y[3]);
    obs[0] = 0.5 * (th_l + th_r) / alpha;
    obs[1] = (th_l - th_r) / alpha;
    obs[2] = 0.5 * (dth_l + dth_r) / alpha;
    obs[3] = (dth_l - dth_r) / alpha;
  }
};

template <class M>
struct Tag {
  using type = M;
};

// Calls fn(Tag<Model>{}) for the model called `name`; throws std::invalid_argument otherwise.
template <class Fn>
decltype(auto) visit_model(const std::string& name, Fn&& fn) {
  if (name == "linear") return fn(Tag<Linear>{});
  if (name == "quartic") return fn(Tag<Quartic>{});
  if (name == "exact") return fn(Tag<Exact>{});
  if (name == "test-forced") return fn(Tag<testing::Forced>{});
  throw std::invalid_argument("unknown model " + name + " (see _odecore.models())");
}

inline std::vector<std::string> model_names() {
  return {"linear", "quartic", "exact", "test-forced"};
}

}  // namespace vmt::ode
