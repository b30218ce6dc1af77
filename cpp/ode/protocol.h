// One unloading experiment, run entirely in C++: mu(t) of the protocol, the generated
// right-hand side, the snap instant, max|psi_A| over the named window and min f along the
// trajectory, all located on the DOP853 dense output.
//
// This mirrors truss/dynamics/_protocols.py (the written-down definitions, owned by the
// reference-path engineer); keep both in sync. Units: natural time t^ = alpha sqrt(k/m) t
// throughout; rate r > 0 is |d mu / d t^|; mu is dimensionless.
//
//   mu(t)  = mu0 - r t                                  ("rest", "slow-manifold": kind 0)
//   mu(t)  = mu0 - r T (u^3 - u^4/2),  u = t/T <= 1     ("ramp": kind 1)
//          = mu0 - r (t - T/2),        t > T
//   t_snap = first upward zero crossing of psi_S (psi_S = 0, dpsi_S/dt > 0)
//   windows: "to-snap" [0, t_snap], "through-snap" [0, t_snap + t_after] (t_after = t_osc in
//            natural time), "interval" [t0, t1] given (natural time; t1 <= t_end),
//            "first-stroke" [0, t_s], t_s the first root of dpsi_S/dt (from + to -) after
//            t_snap, searched up to t_snap + t_after (else an error),
//            "unstable-region" [0, t_u], mu(t_u) = b1/b2, and "to-zero" [0, t_0], mu(t_0) = 0;
//            these two may end before the snap, the run then goes on to the snap (required).
//   t_end:   the snap must come before t_end (else snapped = false, run ends at t_end); the
//            named windows then run to their end even beyond t_end. The run ends at the later
//            of the window's end and the snap (t_final).
//   max|psi_A| over the window: the largest of |psi_A| at the window's end points and at the
//            interior roots of dpsi_A/dt = 0 on the dense output.
//   f(t)   = b1 - b2 mu(t) + b3 psi_S(t)^2, minimum over the same window: end points and the
//            interior roots of df/dt = 2 b3 psi_S dpsi_S - b2 dmu/dt that go from - to +.
//
// Model interface (see models.h):
//   static constexpr int N, NP;           // states, parameters (parameter 0 is mu)
//   static void rhs(double t, const double* y, const double* p, double* dydt);
//   static void observe(const double* y, const double* p, double* obs);  // psi_s, psi_a,
//                                                                         // dpsi_s, dpsi_a
#pragma once

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dop853.h"
#include "roots.h"

namespace vmt::ode {

enum class MuLaw : int { linear = 0, ramp = 1 };
enum class Window : int {
  to_snap = 0,
  through_snap = 1,
  interval = 2,
  first_stroke = 3,
  unstable_region = 4,
  to_zero = 5
};

// Windows that end where mu(t) reaches a level (see window_mu_level).
inline bool is_mu_window(Window w) { return w == Window::unstable_region || w == Window::to_zero; }

struct Protocol {
  MuLaw law = MuLaw::linear;
  double mu0 = 0.35, rate = 0.1, t_ramp = 0.0;

  double mu(double t) const {
    if (law == MuLaw::ramp) {
      const double u = t / t_ramp;
      if (u <= 1.0) return mu0 - rate * t_ramp * (u * u * u - 0.5 * u * u * u * u);
      return mu0 - rate * (t - 0.5 * t_ramp);
    }
    return mu0 - rate * t;
  }
  double mudot(double t) const {
    if (law == MuLaw::ramp) {
      double u = t / t_ramp;
      if (u > 1.0) u = 1.0;
      if (u < 0.0) u = 0.0;
      return -rate * u * u * (3.0 - 2.0 * u);
    }
    return -rate;
  }
};

struct RunConfig {
  Protocol protocol;
  double t_end = 0.0;  // end of the search for the snap (natural time); after the snap the
                       // integration runs to the window's end, wherever it is
  Window window = Window::through_snap;
  double t_after = 0.0;  // "through-snap": window end = t_snap + t_after; "first-stroke": the
                         // end of the stroke is searched up to t_snap + t_after
  double window_start = 0.0, window_end = 0.0;  // "interval": [window_start, window_end]
  double rtol = 1e-10, atol = 1e-12;
  double max_step = std::numeric_limits<double>::infinity();
  double b1 = 0.0, b2 = 0.0, b3 = 0.0;  // f = b1 - b2 mu + b3 psi_S^2
  long max_steps = 1000000;
  double fixed_step = 0.0;  // > 0: fixed steps, no error control (tests only)
};

struct RunResult {
  bool snapped = false;
  double t_snap = std::numeric_limits<double>::quiet_NaN();
  double mu_snap = std::numeric_limits<double>::quiet_NaN();
  double max_abs_psi_a = 0.0, psi_a_at_max = 0.0, t_max = 0.0;
  double f_min = 0.0, t_fmin = 0.0, psi_s_at_fmin = 0.0;
  double t_final = 0.0, mu_final = 0.0;
  long nstep = 0, nfev = 0, nreject = 0;
  double window_end = std::numeric_limits<double>::quiet_NaN();  // NaN: the window never ended
};

// Names of RunResult's fields in the order of the batch output columns (after them come the
// final state's N components).
inline constexpr const char* result_fields[] = {
    "snapped", "t_snap", "mu_snap",   "max_abs_psi_a", "psi_a_at_max", "t_max", "f_min",
    "t_fmin",  "psi_s_at_fmin", "t_final", "mu_final", "nstep", "nfev", "nreject",
    "window_end"};
inline constexpr int n_result_fields = sizeof(result_fields) / sizeof(result_fields[0]);

inline void to_row(const RunResult& r, double* row) {
  const double v[] = {r.snapped ? 1.0 : 0.0,
                      r.t_snap,
                      r.mu_snap,
                      r.max_abs_psi_a,
                      r.psi_a_at_max,
                      r.t_max,
                      r.f_min,
                      r.t_fmin,
                      r.psi_s_at_fmin,
                      r.t_final,
                      r.mu_final,
                      static_cast<double>(r.nstep),
                      static_cast<double>(r.nfev),
                      static_cast<double>(r.nreject),
                      r.window_end};
  for (int k = 0; k < n_result_fields; ++k) row[k] = v[k];
}

inline std::string fmt(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

// The root of a converged brent_root; otherwise std::runtime_error (-> RuntimeError) naming
// what was being located and where.
inline double checked_root(const RootResult& r, const char* what, double lo, double hi) {
  if (r.converged()) return r.x;
  const std::string why = r.status == RootStatus::not_finite
                              ? "the dense output gave a non-finite value"
                              : "no convergence after " + std::to_string(r.iterations) +
                                    " iterations";
  throw std::runtime_error(std::string("root finder failed locating ") + what + " in [" +
                           fmt(lo) + ", " + fmt(hi) + "] (natural time): " + why +
                           " (last iterate t = " + fmt(r.x) + ")");
}

// The level mu_end of a window that ends where mu(t) = mu_end: b1/b2 ("unstable-region", where
// f = b1 - b2 mu + b3 psi_S^2 becomes positive for every psi_S) or 0 ("to-zero").
inline double window_mu_level(const RunConfig& c) {
  return c.window == Window::unstable_region ? c.b1 / c.b2 : 0.0;
}

// Checks of the inputs that do not depend on the model (std::invalid_argument -> ValueError).
inline void validate(const RunConfig& c) {
  auto bad = [](const std::string& what, double v) {
    throw std::invalid_argument(what + " (got " + fmt(v) + ")");
  };
  const Protocol& p = c.protocol;
  if (!(std::isfinite(p.mu0))) bad("mu0 must be finite", p.mu0);
  if (!(p.rate > 0.0) || !std::isfinite(p.rate)) bad("rate must be a finite number > 0", p.rate);
  if (p.law == MuLaw::ramp && (!(p.t_ramp > 0.0) || !std::isfinite(p.t_ramp)))
    bad("t_ramp must be a finite number > 0 for the ramp protocol", p.t_ramp);
  if (!(c.t_end > 0.0) || !std::isfinite(c.t_end)) bad("t_end must be a finite number > 0", c.t_end);
  if (!(c.rtol >= 1e-15 && c.rtol < 1.0)) bad("rtol must be in [1e-15, 1)", c.rtol);
  if (!(c.atol > 0.0) || !std::isfinite(c.atol)) bad("atol must be a finite number > 0", c.atol);
  if (!(c.max_step > 0.0)) bad("max_step must be > 0", c.max_step);
  if (c.window == Window::through_snap && (!(c.t_after >= 0.0) || !std::isfinite(c.t_after)))
    bad("t_after must be a finite number >= 0 for the through-snap window", c.t_after);
  if (c.window == Window::interval &&
      (!(c.window_start >= 0.0) || !(c.window_end > c.window_start) || !std::isfinite(c.window_end)))
    throw std::invalid_argument("the window must satisfy 0 <= start < end < inf (got start = " +
                                fmt(c.window_start) + ", end = " + fmt(c.window_end) + ")");
  if (!std::isfinite(c.b1) || !std::isfinite(c.b2) || !std::isfinite(c.b3))
    throw std::invalid_argument("the coefficients b1, b2, b3 of f must be finite");
  if (c.window == Window::first_stroke && (!(c.t_after > 0.0) || !std::isfinite(c.t_after)))
    bad("t_after (the search for the end of the stroke) must be a finite number > 0 for the "
        "first-stroke window",
        c.t_after);
  if (c.window == Window::unstable_region && !(c.b2 > 0.0))
    bad("b2 must be > 0 for the unstable-region window (it ends at mu = b1/b2)", c.b2);
  if (is_mu_window(c.window) && !(p.mu0 > window_mu_level(c)))
    throw std::invalid_argument("mu0 must be above the level mu = " + fmt(window_mu_level(c)) +
                                " at which the window ends (got " + fmt(p.mu0) + ")");
  if (c.max_steps < 1) bad("max_steps must be >= 1", static_cast<double>(c.max_steps));
  if (!(c.fixed_step >= 0.0) || !std::isfinite(c.fixed_step))
    bad("fixed_step must be a finite number >= 0", c.fixed_step);
}

template <class Model>
class ProtocolRun {
 public:
  static constexpr int N = Model::N;
  static constexpr int NP = Model::NP;

  // The right-hand side seen by the integrator: parameter 0 is mu(t) of the protocol.
  struct Rhs {
    const Protocol* proto;
    double p[NP];
    void operator()(double t, const double* y, double* dydt) {
      p[0] = proto->mu(t);
      Model::rhs(t, y, p, dydt);
    }
  };

  ProtocolRun(const double* y0, const double* params, const RunConfig& cfg) : cfg_(cfg) {
    validate(cfg_);
    rhs_.proto = &cfg_.protocol;
    for (int k = 0; k < NP; ++k) {
      rhs_.p[k] = params[k];
      if (k > 0 && !std::isfinite(params[k]))
        throw std::invalid_argument("model parameter " + std::to_string(k) +
                                    " must be finite (got " + fmt(params[k]) + ")");
    }
    for (int i = 0; i < N; ++i) y0_[i] = y0[i];
  }

  // y_final (optional, N doubles): the state at t_final, the end of the run (the window's end,
  // or the snap if that comes later). record (optional): the accepted step points (t, y) up to
  // t_final, followed by that end point; y is appended row by row (N values per point).
  RunResult run(double* y_final = nullptr, std::vector<double>* rec_t = nullptr,
                std::vector<double>* rec_y = nullptr) {
    RunResult r;
    Dop853<N, Rhs> ode(rhs_, 0.0, y0_, cfg_.t_end, cfg_.rtol, cfg_.atol, cfg_.max_step,
                       cfg_.fixed_step);
    const Protocol& pr = cfg_.protocol;
    const Window win = cfg_.window;
    const bool mu_window = is_mu_window(win);
    const double mu_level = window_mu_level(cfg_);

    auto record = [&](double t, const double* y) {
      if (!rec_t) return;
      rec_t->push_back(t);
      for (int i = 0; i < N; ++i) rec_y->push_back(y[i]);
    };
    record(0.0, ode.y);
    double obs_old[4], obs_new[4];
    observe_at(0.0, ode.y, obs_old);
    const double w0 = win == Window::interval ? cfg_.window_start : 0.0;
    double t_win = std::numeric_limits<double>::infinity();  // window end once known
    if (win == Window::interval) {
      t_win = cfg_.window_end;
      if (t_win < cfg_.t_end) ode.set_bound(t_win);
    }
    r.max_abs_psi_a = -1.0;  // no candidate yet
    r.f_min = std::numeric_limits<double>::infinity();
    if (w0 == 0.0) {  // the window's start point is a candidate for both extrema
      consider_psi_a(r, 0.0, obs_old[1]);
      consider_f(r, 0.0, obs_old);
    }

    bool done = false, window_ended = false;
    // The run ends at t (in the current step [t_old, t]): final state, last recorded point.
    auto finish = [&](double t) {
      r.t_final = t;
      double y_end[N];
      if (t < ode.t) {
        ode.prepare_dense();
        ode.interp_all(t, y_end);
      } else {
        for (int i = 0; i < N; ++i) y_end[i] = ode.y[i];
      }
      if (y_final)
        for (int i = 0; i < N; ++i) y_final[i] = y_end[i];
      record(t, y_end);
      done = true;
    };
    while (!done) {
      if (ode.nstep >= cfg_.max_steps) {
        throw std::runtime_error("no end of the window after max_steps = " +
                                 std::to_string(cfg_.max_steps) + " steps (t = " + fmt(ode.t) +
                                 ", mu = " + fmt(pr.mu(ode.t)) +
                                 "); raise max_steps or check the rate");
      }
      ode.step();
      const double ta = ode.t_old, tb = ode.t;
      observe_at(tb, ode.y, obs_new);

      // 1. Snap: first upward zero crossing of psi_S in (ta, tb].
      if (!r.snapped && obs_old[0] < 0.0 && obs_new[0] >= 0.0) {
        ode.prepare_dense();
        auto g = [&](double t) { return observe_interp(ode, t, 0); };
        const double ts = checked_root(brent_root(g, ta, tb, obs_old[0], obs_new[0]),
                                       "the snap (psi_S = 0)", ta, tb);
        r.snapped = true;
        r.t_snap = ts;
        r.mu_snap = pr.mu(ts);
        if (win == Window::to_snap) t_win = ts;
        else if (win == Window::through_snap) t_win = ts + cfg_.t_after;
        // Later steps land on the window end, which may lie beyond t_end: t_end only bounds
        // the search for the snap (mirrors the reference path's second segment).
        if (t_win > tb && std::isfinite(t_win)) ode.set_bound(t_win);
        if (!window_ended) {
          // The windows whose end is still to come are searched beyond t_end too: the stroke
          // up to t_snap + t_after, mu = mu_end up to an instant past it.
          double reach = ode.bound();
          if (win == Window::first_stroke) reach = ts + cfg_.t_after;
          else if (mu_window)
            reach = (pr.mu0 - mu_level) / pr.rate + (pr.law == MuLaw::ramp ? pr.t_ramp : 0.0) +
                    1.0;
          if (reach > ode.bound()) ode.set_bound(reach);
        } else {
          finish(ts);  // the window closed before the snap: the run ends at the snap
        }
      }

      // 2. The end of a window defined by the trajectory, once, inside (ta, tb].
      if (!done && !std::isfinite(t_win)) {
        if (win == Window::first_stroke && r.snapped) {
          // first root of dpsi_S/dt from + to - after the snap
          double lo = ta, dlo = obs_old[2];
          if (r.t_snap > ta) {
            double o[4];
            ode.prepare_dense();
            observe_interp_all(ode, r.t_snap, o);
            lo = r.t_snap;
            dlo = o[2];
          }
          if (!(dlo > 0.0)) {
            t_win = lo;  // degenerate: psi_S crossed zero at rest
          } else if (obs_new[2] <= 0.0) {
            ode.prepare_dense();
            auto g = [&](double t) { return observe_interp(ode, t, 2); };
            t_win = checked_root(brent_root(g, lo, tb, dlo, obs_new[2]),
                                 "the end of the first stroke (dpsi_S/dt = 0)", lo, tb);
          }
        } else if (mu_window) {
          const double ga = pr.mu(ta) - mu_level, gb = pr.mu(tb) - mu_level;
          if (ga > 0.0 && gb <= 0.0) {
            auto g = [&](double t) { return pr.mu(t) - mu_level; };
            t_win = checked_root(brent_root(g, ta, tb, ga, gb),
                                 "the end of the window (mu = mu_end)", ta, tb);
          }
        }
      }

      // 3. The part [lo, hi] of this step inside the window.
      const double lo = ta > w0 ? ta : w0;
      const double hi = tb < t_win ? tb : t_win;
      if (!done && !window_ended && hi >= lo && tb >= w0) {
        double obs_lo[4], obs_hi[4];
        if (lo > ta) {  // the window starts inside this step: its start point is a candidate
          ode.prepare_dense();
          observe_interp_all(ode, lo, obs_lo);
          consider_psi_a(r, lo, obs_lo[1]);
          consider_f(r, lo, obs_lo);
        } else {
          for (int k = 0; k < 4; ++k) obs_lo[k] = obs_old[k];
        }
        if (hi < tb) {
          ode.prepare_dense();
          observe_interp_all(ode, hi, obs_hi);
        } else {
          for (int k = 0; k < 4; ++k) obs_hi[k] = obs_new[k];
        }
        if (hi > lo) {
          // psi_A extremum: sign change of dpsi_A/dt.
          if (obs_hi[3] == 0.0) {
            consider_psi_a(r, hi, obs_hi[1]);
          } else if (obs_lo[3] != 0.0 && (obs_lo[3] < 0.0) != (obs_hi[3] < 0.0)) {
            ode.prepare_dense();
            auto g = [&](double t) { return observe_interp(ode, t, 3); };
            const double te = checked_root(brent_root(g, lo, hi, obs_lo[3], obs_hi[3]),
                                           "an extremum of psi_A (dpsi_A/dt = 0)", lo, hi);
            double o[4];
            observe_interp_all(ode, te, o);
            consider_psi_a(r, te, o[1]);
          }
          // f minimum: df/dt from - to +.
          const double da = dfdt(lo, obs_lo), dc = dfdt(hi, obs_hi);
          if (da < 0.0 && dc >= 0.0) {
            ode.prepare_dense();
            auto g = [&](double t) {
              double o[4];
              observe_interp_all(ode, t, o);
              return dfdt(t, o);
            };
            const double te = checked_root(brent_root(g, lo, hi, da, dc),
                                           "a minimum of f (df/dt = 0)", lo, hi);
            double o[4];
            observe_interp_all(ode, te, o);
            consider_f(r, te, o);
          }
        }
        if (hi >= t_win) {
          // The window ends inside (or at the end of) this step: its end point is a
          // candidate; the run is over unless the snap is still to come.
          consider_psi_a(r, hi, obs_hi[1]);
          consider_f(r, hi, obs_hi);
          r.window_end = hi;
          window_ended = true;
          if (win == Window::interval || r.snapped)
            finish(r.snapped && r.t_snap > hi ? r.t_snap : hi);
        }
      }
      if (!done && ode.finished()) {
        if (r.snapped && !window_ended && (win == Window::first_stroke || mu_window))
          throw std::runtime_error(
              std::string("the window did not end: no ") +
              (mu_window ? "mu = mu_end" : "end of the first stroke (dpsi_S/dt = 0)") +
              " between the snap at t = " + fmt(r.t_snap) + " and t = " + fmt(tb) +
              " (natural time)");
        // End of the integration interval (t_end, no snap) before the window's end.
        if (tb >= w0 && !window_ended) {
          consider_psi_a(r, tb, obs_new[1]);
          consider_f(r, tb, obs_new);
        }
        r.t_final = tb;
        if (y_final)
          for (int i = 0; i < N; ++i) y_final[i] = ode.y[i];
        record(tb, ode.y);
        done = true;
      }
      if (!done) record(tb, ode.y);  // finish() records the run's end point
      for (int k = 0; k < 4; ++k) obs_old[k] = obs_new[k];
    }
    r.mu_final = pr.mu(r.t_final);
    r.nstep = ode.nstep;
    r.nfev = ode.nfev;
    r.nreject = ode.nreject;
    return r;
  }

 private:
  void observe_at(double t, const double* y, double* obs) {
    double p[NP];
    for (int k = 0; k < NP; ++k) p[k] = rhs_.p[k];
    p[0] = cfg_.protocol.mu(t);
    Model::observe(y, p, obs);
  }
  template <class Ode>
  void observe_interp_all(const Ode& ode, double t, double* obs) {
    double y[N];
    ode.interp_all(t, y);
    observe_at(t, y, obs);
  }
  template <class Ode>
  double observe_interp(const Ode& ode, double t, int k) {
    double obs[4];
    observe_interp_all(ode, t, obs);
    return obs[k];
  }
  double f_of(double t, const double* obs) const {
    return cfg_.b1 - cfg_.b2 * cfg_.protocol.mu(t) + cfg_.b3 * obs[0] * obs[0];
  }
  double dfdt(double t, const double* obs) const {
    return 2.0 * cfg_.b3 * obs[0] * obs[2] - cfg_.b2 * cfg_.protocol.mudot(t);
  }
  static void consider_psi_a(RunResult& r, double t, double psi_a) {
    if (std::abs(psi_a) > r.max_abs_psi_a) {
      r.max_abs_psi_a = std::abs(psi_a);
      r.psi_a_at_max = psi_a;
      r.t_max = t;
    }
  }
  void consider_f(RunResult& r, double t, const double* obs) const {
    const double fv = f_of(t, obs);
    if (fv < r.f_min) {
      r.f_min = fv;
      r.t_fmin = t;
      r.psi_s_at_fmin = obs[0];
    }
  }

  RunConfig cfg_;
  Rhs rhs_;
  double y0_[N];
};

}  // namespace vmt::ode
