// Explicit Dormand-Prince 8(5,3) integrator with 7th-order dense output.
//
// A line-by-line mirror of SciPy's `solve_ivp(method="DOP853")` (scipy/integrate/_ivp/rk.py),
// itself after Hairer's dop853.f, so that the compiled and the reference path take the same
// steps on the same problem:
//   * the coefficients come from the generated header dop853_coefficients.h (SciPy's tables);
//   * the error norm is SciPy's: with scale_i = atol + rtol * max(|y_i|, |y_new_i|),
//       err = |h| * ||e5/scale||^2 / sqrt(n * (||e5/scale||^2 + 0.01 ||e3/scale||^2))
//     (RMS norms), which is Hairer's combination of the 5th- and 3rd-order estimators;
//   * step-size control: factor = SAFETY * err^(-1/8), clipped to [MIN_FACTOR, MAX_FACTOR]
//     (no increase right after a rejection), SAFETY = 0.9, MIN_FACTOR = 0.2, MAX_FACTOR = 10;
//   * the initial step is SciPy's select_initial_step (Hairer, Solving ODEs I, Sec. II.4);
//   * a step shorter than 10 ulp(t) is an error (std::runtime_error), never a NaN.
// The dense output (3 extra stages) is only computed for the steps that need it.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "dop853_coefficients.h"

namespace vmt::ode {

namespace detail {

// out_i = y_i + h * sum_j A[S][j] K[j][i], skipping the structural zeros of the tableau at
// compile time (with -fno-fast-math the compiler may not drop a multiplication by 0.0).
template <int S, int N, std::size_t... J>
inline void stage_arg(const double (&K)[dop853::n_stages_extended][N], const double* y, double h,
                      double* out, std::index_sequence<J...>) {
  for (int i = 0; i < N; ++i) {
    double acc = 0.0;
    ((dop853::A[S][J] != 0.0 ? (void)(acc += dop853::A[S][J] * K[J][i]) : (void)0), ...);
    out[i] = y[i] + h * acc;
  }
}

template <int N, std::size_t... J>
inline void combine_b(const double (&K)[dop853::n_stages_extended][N], const double* y, double h,
                      double* out, std::index_sequence<J...>) {
  for (int i = 0; i < N; ++i) {
    double acc = 0.0;
    ((dop853::B[J] != 0.0 ? (void)(acc += dop853::B[J] * K[J][i]) : (void)0), ...);
    out[i] = y[i] + h * acc;
  }
}

template <int N, std::size_t... J>
inline void combine_err(const double (&K)[dop853::n_stages_extended][N], const double* scale,
                        double& e5sq, double& e3sq, std::index_sequence<J...>) {
  e5sq = 0.0;
  e3sq = 0.0;
  for (int i = 0; i < N; ++i) {
    double e5 = 0.0, e3 = 0.0;
    ((dop853::E5[J] != 0.0 ? (void)(e5 += dop853::E5[J] * K[J][i]) : (void)0), ...);
    ((dop853::E3[J] != 0.0 ? (void)(e3 += dop853::E3[J] * K[J][i]) : (void)0), ...);
    e5 /= scale[i];
    e3 /= scale[i];
    e5sq += e5 * e5;
    e3sq += e3 * e3;
  }
}

template <int R, int N, std::size_t... J>
inline double dense_row(const double (&K)[dop853::n_stages_extended][N], int i,
                        std::index_sequence<J...>) {
  double acc = 0.0;
  ((dop853::D[R][J] != 0.0 ? (void)(acc += dop853::D[R][J] * K[J][i]) : (void)0), ...);
  return acc;
}

inline double rms(const double* x, const double* scale, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double v = x[i] / scale[i];
    s += v * v;
  }
  return std::sqrt(s / n);
}

}  // namespace detail

// Rhs: callable `void(double t, const double* y, double* dydt)`.
template <int N, class Rhs>
class Dop853 {
 public:
  static constexpr int NS = dop853::n_stages;            // 12
  static constexpr int NSE = dop853::n_stages_extended;  // 16
  static constexpr double SAFETY = 0.9;
  static constexpr double MIN_FACTOR = 0.2;
  static constexpr double MAX_FACTOR = 10.0;
  static constexpr double ERROR_EXPONENT = -1.0 / 8.0;  // -1 / (error_estimator_order + 1)

  // fixed_step > 0: take steps of exactly that size with no error control (for convergence-order
  // tests only; the last step is shortened to land on t_bound).
  Dop853(Rhs& rhs, double t0, const double* y0, double t_bound, double rtol, double atol,
         double max_step = std::numeric_limits<double>::infinity(), double fixed_step = 0.0)
      : t(t0), t_old(t0), rhs_(rhs), t_bound_(t_bound), rtol_(rtol), atol_(atol),
        max_step_(max_step), fixed_step_(fixed_step) {
    for (int i = 0; i < N; ++i) {
      if (!std::isfinite(y0[i])) {
        std::ostringstream msg;
        msg << "initial state y0[" << i << "] must be finite (got " << y0[i] << ")";
        throw std::invalid_argument(msg.str());
      }
      y[i] = y0[i];
      y_old[i] = y0[i];
    }
    eval(t, y, f);
    for (int i = 0; i < N; ++i) {
      if (!std::isfinite(f[i])) {
        std::ostringstream msg;
        msg << "right-hand side is not finite at the initial state (component " << i << ")";
        throw std::invalid_argument(msg.str());
      }
    }
    h_abs_ = fixed_step_ > 0.0 ? fixed_step_ : select_initial_step();
  }

  // Move the end of the integration interval (steps are clipped to land on it).
  void set_bound(double t_bound) { t_bound_ = t_bound; }
  double bound() const { return t_bound_; }
  bool finished() const { return t >= t_bound_; }

  // One accepted step from t to t_new; throws std::runtime_error if the step size underflows.
  void step() {
    const double min_step = 10.0 * std::abs(std::nextafter(t, INF) - t);
    double h_abs = h_abs_;
    if (h_abs > max_step_) h_abs = max_step_;
    else if (h_abs < min_step) h_abs = min_step;
    bool rejected = false;
    double y_new[N];
    for (;;) {
      if (h_abs < min_step) {
        std::ostringstream msg;
        msg.precision(17);
        msg << "step size underflow at t = " << t << " (h = " << h_abs
            << "): the problem is too stiff or singular for rtol = " << rtol_
            << ", atol = " << atol_;
        throw std::runtime_error(msg.str());
      }
      double t_new = t + h_abs;
      if (t_new > t_bound_) t_new = t_bound_;
      const double h = t_new - t;
      h_abs = std::abs(h);
      rk_step(h, y_new);
      if (fixed_step_ > 0.0) {
        accept(t_new, h, y_new);
        h_abs_ = fixed_step_;
        return;
      }
      double scale[N];
      for (int i = 0; i < N; ++i)
        scale[i] = atol_ + std::max(std::abs(y[i]), std::abs(y_new[i])) * rtol_;
      double e5sq, e3sq;
      detail::combine_err<N>(K, scale, e5sq, e3sq, std::make_index_sequence<NS + 1>{});
      double err;
      if (e5sq == 0.0 && e3sq == 0.0) err = 0.0;
      else err = h_abs * e5sq / std::sqrt((e5sq + 0.01 * e3sq) * N);
      if (!std::isfinite(err)) err = INF;  // a non-finite trial state: reject and shrink
      if (err < 1.0) {
        double factor = err == 0.0 ? MAX_FACTOR
                                   : std::min(MAX_FACTOR, SAFETY * std::pow(err, ERROR_EXPONENT));
        if (rejected) factor = std::min(1.0, factor);
        h_abs *= factor;
        accept(t_new, h, y_new);
        h_abs_ = h_abs;
        return;
      }
      h_abs *= std::isfinite(err) ? std::max(MIN_FACTOR, SAFETY * std::pow(err, ERROR_EXPONENT))
                                  : MIN_FACTOR;
      rejected = true;
      ++nreject;
    }
  }

  // Coefficients of the 7th-order interpolant on [t_old, t] (3 extra right-hand-side calls).
  void prepare_dense() {
    if (dense_ready_) return;
    const double h = h_prev_;
    double arg[N];
    extra_stage<NS + 1>(h, arg);
    extra_stage<NS + 2>(h, arg);
    extra_stage<NS + 3>(h, arg);
    for (int i = 0; i < N; ++i) {
      const double dy = y[i] - y_old[i];
      F_[0][i] = dy;
      F_[1][i] = h * K[0][i] - dy;
      F_[2][i] = 2.0 * dy - h * (f[i] + K[0][i]);
      F_[3][i] = h * detail::dense_row<0, N>(K, i, std::make_index_sequence<NSE>{});
      F_[4][i] = h * detail::dense_row<1, N>(K, i, std::make_index_sequence<NSE>{});
      F_[5][i] = h * detail::dense_row<2, N>(K, i, std::make_index_sequence<NSE>{});
      F_[6][i] = h * detail::dense_row<3, N>(K, i, std::make_index_sequence<NSE>{});
    }
    dense_ready_ = true;
  }

  // Component i of the dense output at tt in [t_old, t] (prepare_dense() first).
  double interp(int i, double tt) const {
    const double x = (tt - t_old) / h_prev_;
    const double u = 1.0 - x;
    double v = F_[6][i];
    v *= x;
    v += F_[5][i];
    v *= u;
    v += F_[4][i];
    v *= x;
    v += F_[3][i];
    v *= u;
    v += F_[2][i];
    v *= x;
    v += F_[1][i];
    v *= u;
    v += F_[0][i];
    v *= x;
    return v + y_old[i];
  }

  void interp_all(double tt, double* out) const {
    for (int i = 0; i < N; ++i) out[i] = interp(i, tt);
  }

  bool dense_ready() const { return dense_ready_; }

  // Current and previous accepted points.
  double t, t_old;
  double y[N], y_old[N], f[N];
  long nfev = 0, nstep = 0, nreject = 0;

 private:
  static constexpr double INF = std::numeric_limits<double>::infinity();

  void eval(double tt, const double* yy, double* dydt) {
    rhs_(tt, yy, dydt);
    ++nfev;
  }

  template <int S>
  void one_stage(double h, double* arg) {
    detail::stage_arg<S, N>(K, y, h, arg, std::make_index_sequence<S>{});
    eval(t + dop853::C[S] * h, arg, K[S]);
  }

  template <std::size_t... S>
  void all_stages(double h, double* arg, std::index_sequence<S...>) {
    (one_stage<static_cast<int>(S) + 1>(h, arg), ...);
  }

  void rk_step(double h, double* y_new) {
    for (int i = 0; i < N; ++i) K[0][i] = f[i];
    double arg[N];
    all_stages(h, arg, std::make_index_sequence<NS - 1>{});  // stages 1 .. 11
    detail::combine_b<N>(K, y, h, y_new, std::make_index_sequence<NS>{});
    eval(t + h, y_new, K[NS]);  // FSAL: f(t + h, y_new) is the next step's K[0]
  }

  template <int S>
  void extra_stage(double h, double* arg) {
    // Stages of the dense output are evaluated from the step's start (t_old, y_old).
    for (int i = 0; i < N; ++i) {
      double acc = 0.0;
      for (int j = 0; j < S; ++j) acc += dop853::A[S][j] * K[j][i];
      arg[i] = y_old[i] + h * acc;
    }
    eval(t_old + dop853::C[S] * h, arg, K[S]);
  }

  void accept(double t_new, double h, const double* y_new) {
    for (int i = 0; i < N; ++i) {
      y_old[i] = y[i];
      y[i] = y_new[i];
      f[i] = K[NS][i];
    }
    t_old = t;
    t = t_new;
    h_prev_ = h;
    dense_ready_ = false;
    ++nstep;
  }

  double select_initial_step() {
    const double interval = std::abs(t_bound_ - t);
    if (interval == 0.0) return 0.0;
    double scale[N];
    for (int i = 0; i < N; ++i) scale[i] = atol_ + std::abs(y[i]) * rtol_;
    const double d0 = detail::rms(y, scale, N);
    const double d1 = detail::rms(f, scale, N);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = std::min(h0, interval);
    double y1[N], f1[N], df[N];
    for (int i = 0; i < N; ++i) y1[i] = y[i] + h0 * f[i];
    eval(t + h0, y1, f1);
    for (int i = 0; i < N; ++i) df[i] = f1[i] - f[i];
    const double d2 = detail::rms(df, scale, N) / h0;
    double h1;
    if (d1 <= 1e-15 && d2 <= 1e-15) h1 = std::max(1e-6, h0 * 1e-3);
    else h1 = std::pow(0.01 / std::max(d1, d2), 1.0 / 8.0);  // 1 / (error order + 1)
    return std::min({100.0 * h0, h1, interval, max_step_});
  }

  Rhs& rhs_;
  double t_bound_, rtol_, atol_, max_step_, fixed_step_;
  double h_abs_ = 0.0, h_prev_ = 0.0;
  bool dense_ready_ = false;
  double K[NSE][N] = {};
  double F_[dop853::interpolator_power][N] = {};
};

}  // namespace vmt::ode
