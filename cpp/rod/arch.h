// The snapping arch: a Rod with both ends clamped, an imposed end-shortening, statics (Newton)
// and dynamics (Newmark-beta with beta = 1/4, gamma = 1/2, or implicit Euler), step rejection.
//
// Nondimensional units: L = 1, B = 1, rho A = 1 (time in L^2 sqrt(rhoA/B), forces per unit
// length in B/L^3). Geometry and sign conventions:
//   * the left end is at (x_L, 0), the right end at (x_R, 0), x_R - x_L = 1 - dL, dL = alpha^2 mu;
//   * the rod's tangent angle at the left clamp is +alpha_L = +alpha (1 + dalpha/2) and at the
//     right clamp -alpha_R = -alpha (1 - dalpha/2) (angles counter-clockwise from +x). The clamps
//     thus point upward: the NATURAL state is the arch bulging up (midpoint height h > 0), the
//     INVERTED state has h < 0. (This is the paper's V/W picture reflected in y -> -y; it matches
//     the truss, whose masses lie above the clamps, theta_L, theta_R > 0, in the natural state.)
//   * theta = the tangent angle at the arclength midpoint, counter-clockwise from +x (bisector of
//     the two edges meeting at the middle node); h = the midpoint height.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "banded.h"
#include "common/constants.h"
#include "rod.h"

namespace vmt::rod {

// ---------------------------------------------------------------- shallow-arch closed forms
// Symmetric equilibria of the inextensible shallow clamped arch, w'''' + tau^2 w'' = 0 on
// [-1/2, 1/2] with w(+-1/2) = 0, w'(-1/2) = alpha, w'(1/2) = -alpha:
//   w = alpha (cos(tau xi) - cos(tau/2)) / (tau sin(tau/2)),
//   mu(tau) = (1 - sin(tau)/tau) / (4 sin^2(tau/2)),  h/alpha = tan(tau/4)/tau.
inline double shallow_mu(double tau) {
  const double s = std::sin(0.5 * tau);
  return (1.0 - std::sin(tau) / tau) / (4.0 * s * s);
}

// tau at the fold (minimum of mu on the inverted branch tau in (2 pi, 4 pi)), golden section.
inline double shallow_fold_tau() {
  double a = 2 * pi + 0.5, b = 4 * pi - 0.5;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  for (int it = 0; it < 200; ++it) {
    if (shallow_mu(c) < shallow_mu(d))
      b = d;
    else
      a = c;
    c = b - g * (b - a);
    d = a + g * (b - a);
  }
  return 0.5 * (a + b);
}

// tau on the stable inverted branch (2 pi, tau_fold) with mu(tau) = mu; throws below the fold.
inline double shallow_inverted_tau(double mu) {
  const double tf = shallow_fold_tau();
  const double muf = shallow_mu(tf);
  if (!(mu > muf)) {
    std::ostringstream os;
    os << "mu0 must exceed the fold of the inverted branch, mu* = " << muf
       << " (shallow-arch value), to start from an inverted equilibrium (got " << mu << ")";
    throw std::invalid_argument(os.str());
  }
  double lo = 2 * pi + 1e-9, hi = tf;  // mu decreasing on (2 pi, tau_fold)
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    if (shallow_mu(m) > mu)
      lo = m;
    else
      hi = m;
  }
  return 0.5 * (lo + hi);
}

// ---------------------------------------------------------------- configuration and result
// The integer codes of ArchConfig's protocol, scheme and branch (as set from Python).
enum class Loading : int { symmetric = 0, right_end = 1, left_end = 2 };
enum class Scheme : int { newmark = 0, implicit_euler = 1 };
enum class Branch : int { inverted = 0, natural = 1 };

struct ArchConfig {
  int n_nodes = 101;
  double extensibility = 1e-7;  // B / (EA L^2)
  double alpha = 0.1;           // mean clamp angle (rad)
  double dalpha = 0.0;          // relative imperfection delta alpha / alpha
  double mu0 = 0.35;            // initial end-shortening / (alpha^2 L)
  double rate = 0.1;            // |dmu/dt| in units of 1/t_star (> 0)
  double t_star = 0.108;        // time unit of the rate, in L^2 sqrt(rhoA/B)
  int protocol = 0;             // Loading: 0 both ends at half speed; 1 right end moves; 2 left end moves
  double t_hold = 0.0;          // ends held fixed at mu0 for 0 <= t < t_hold, unloading afterwards
  double t_ramp = 0.0;          // smooth start of the end speed over t_ramp (0: sudden start from rest)
  double force = 0.0;           // horizontal body force per unit length (B/L^3), +x
  double force_start = 0.0;     // pulse on for force_start < t <= force_start + force_duration
  double force_duration = 0.0;
  double damping = 0.0;         // viscous force -damping * rhoA * velocity (1/time)
  int scheme = 0;               // Scheme: 0 Newmark (beta 1/4, gamma 1/2); 1 implicit Euler
  double dt = 1e-3;             // nominal time step
  double t_end = 1.0;           // end of the run (hard limit)
  double t_after_snap = -1.0;   // stop this long after the snap (< 0: run to t_end)
  double newton_rtol = 1e-10;   // Newton: |dq|_inf <= atol + rtol |q - q_n|_inf
  double newton_atol = 1e-13;  // L units
  int max_newton = 25;
  int max_halvings = 12;
  double static_tol = 1e-8;     // required |grad E|_inf of the initial equilibrium (B/L^2)
  int record_every = 1;
  std::vector<double> shape_times;
  std::vector<double> v0;       // optional initial velocity of the free dofs (empty: at rest)
  int branch = 0;               // Branch of the start: 0 inverted (h < 0), 1 natural (h > 0)
};

struct ArchResult {
  std::vector<double> t, mu, theta, h, e_kin, e_bend, e_stretch, work;
  std::vector<double> shapes;       // n_shapes * n_nodes * 2
  std::vector<double> shape_t;      // actual instants of the shapes
  std::vector<double> q0;           // initial positions, n_nodes * 2
  double static_residual = 0.0;
  int static_iterations = 0;
  double theta0 = 0.0, h0 = 0.0;
  double t_snap = std::numeric_limits<double>::quiet_NaN();
  bool snapped = false;
  long steps = 0, rejected = 0, newton_iterations = 0;
  double min_dt = 0.0;
};

inline void check_config(const ArchConfig& c) {
  auto bad = [](const std::string& what, double v) {
    std::ostringstream os;
    os << what << " (got " << v << ")";
    throw std::invalid_argument(os.str());
  };
  auto fin = [](double v) { return std::isfinite(v); };
  if (c.n_nodes < 5 || c.n_nodes % 2 == 0) bad("n_nodes must be an odd integer >= 5", c.n_nodes);
  if (!(c.extensibility > 0) || !fin(c.extensibility)) bad("extensibility must be a finite number > 0", c.extensibility);
  if (!(c.alpha > 0 && c.alpha < pi / 2)) bad("alpha must be a clamp angle in (0, pi/2) rad", c.alpha);
  if (!fin(c.dalpha)) bad("dalpha must be finite", c.dalpha);
  const double al = c.alpha * (1 + 0.5 * c.dalpha), ar = c.alpha * (1 - 0.5 * c.dalpha);
  if (!(al > 0 && al < pi / 2)) bad("left clamp angle alpha (1 + dalpha/2) must lie in (0, pi/2) rad", al);
  if (!(ar > 0 && ar < pi / 2)) bad("right clamp angle alpha (1 - dalpha/2) must lie in (0, pi/2) rad", ar);
  if (!(c.mu0 > 0) || !fin(c.mu0)) bad("mu0 must be a finite number > 0", c.mu0);
  if (!(c.alpha * c.alpha * c.mu0 < 0.5)) bad("end-shortening alpha^2 mu0 must be < 0.5 L", c.alpha * c.alpha * c.mu0);
  if (!(c.rate > 0) || !fin(c.rate)) bad("rate |dmu/dt| must be a finite number > 0 (per t_star)", c.rate);
  if (!(c.t_star > 0) || !fin(c.t_star)) bad("t_star must be a finite number > 0", c.t_star);
  if (c.protocol < 0 || c.protocol > 2) bad("protocol must be 0 (symmetric), 1 (right end) or 2 (left end)", c.protocol);
  if (!(c.t_hold >= 0) || !fin(c.t_hold)) bad("t_hold must be a finite number >= 0", c.t_hold);
  if (c.branch < 0 || c.branch > 1) bad("branch must be 0 (inverted) or 1 (natural)", c.branch);
  if (!(c.t_ramp >= 0) || !fin(c.t_ramp)) bad("t_ramp must be a finite number >= 0", c.t_ramp);
  if (!fin(c.force)) bad("force must be finite", c.force);
  if (!(c.force_start >= 0) || !fin(c.force_start)) bad("force_start must be a finite number >= 0", c.force_start);
  if (!(c.force_duration >= 0) || !fin(c.force_duration)) bad("force_duration must be a finite number >= 0", c.force_duration);
  if (!(c.damping >= 0) || !fin(c.damping)) bad("damping must be a finite number >= 0", c.damping);
  if (c.scheme < 0 || c.scheme > 1) bad("scheme must be 0 (Newmark) or 1 (implicit Euler)", c.scheme);
  if (!(c.dt > 0) || !fin(c.dt)) bad("dt must be a finite number > 0", c.dt);
  if (!(c.t_end > 0) || !fin(c.t_end)) bad("t_end must be a finite number > 0", c.t_end);
  if (!fin(c.t_after_snap)) bad("t_after_snap must be finite", c.t_after_snap);
  if (c.max_newton < 1) bad("max_newton must be >= 1", c.max_newton);
  if (c.max_halvings < 0) bad("max_halvings must be >= 0", c.max_halvings);
  if (!(c.static_tol > 0)) bad("static_tol must be > 0", c.static_tol);
  if (c.record_every < 1) bad("record_every must be >= 1", c.record_every);
  for (double s : c.shape_times)
    if (!(s >= 0) || !fin(s)) bad("shape_times must be finite and >= 0", s);
}

// "<what> (pivot p in column k of the banded LU)" for a failed BandMatrix::factor().
inline std::string lu_failure(const std::string& what, const LuStatus& lu) {
  std::ostringstream os;
  os << what << " (zero or non-finite pivot " << lu.pivot << " in column " << lu.column
     << " of the banded LU)";
  return os.str();
}

// Outcome of one implicit time step (Arch::step); anything but converged rejects the step.
enum class StepStatus {
  converged,
  kinked,             // a turning angle reached 0.95 pi during the Newton iteration
  singular_jacobian,  // the banded LU of the Newton matrix met a zero or non-finite pivot
  not_finite,         // a non-finite Newton correction
  not_converging,     // the corrections stopped decreasing quadratically
  max_iterations,     // not converged within max_newton iterations
};

inline const char* describe(StepStatus s) {
  switch (s) {
    case StepStatus::converged:
      return "converged";
    case StepStatus::kinked:
      return "kinked configuration (a turning angle reached 0.95 pi)";
    case StepStatus::singular_jacobian:
      return "singular Newton matrix (zero or non-finite pivot in its banded LU)";
    case StepStatus::not_finite:
      return "non-finite Newton correction";
    case StepStatus::not_converging:
      return "Newton corrections stopped decreasing quadratically";
    case StepStatus::max_iterations:
      return "max_newton iterations reached";
  }
  return "unknown";
}

// ---------------------------------------------------------------- the arch
class Arch {
 public:
  explicit Arch(const ArchConfig& c)
      : cfg_((check_config(c), c)),
        rod_(c.n_nodes, c.extensibility, c.alpha * (1 + 0.5 * c.dalpha), -c.alpha * (1 - 0.5 * c.dalpha)) {
    n_ = rod_.ndof();
    J_.resize(n_, KD, KD);
  }

  const Rod& rod() const { return rod_; }
  int ndof() const { return n_; }

  // The integer codes of the configuration as enums (check_config has validated them).
  Loading loading() const { return static_cast<Loading>(cfg_.protocol); }
  Scheme scheme() const { return static_cast<Scheme>(cfg_.scheme); }
  Branch branch() const { return static_cast<Branch>(cfg_.branch); }

  // End-shortening history: mu(t) = mu0 - (rate / t_star) * g(t), g = t or the smooth ramp.
  double mu_at(double t) const {
    const double r = cfg_.rate / cfg_.t_star;
    t = std::max(0.0, t - cfg_.t_hold);
    double g;
    const double T = cfg_.t_ramp;
    if (T > 0 && t < T) {
      const double u = t / T;
      g = T * (u * u * u - 0.5 * u * u * u * u);  // integral of u^2 (3 - 2u)
    } else if (T > 0) {
      g = 0.5 * T + (t - T);
    } else {
      g = t;
    }
    return cfg_.mu0 - r * g;
  }
  void set_ends_for_mu(double mu) {
    const double dL = cfg_.alpha * cfg_.alpha * mu;
    double xl = 0.0, xr = 1.0;
    switch (loading()) {
      case Loading::symmetric:
        xl = 0.5 * dL;
        xr = 1.0 - 0.5 * dL;
        break;
      case Loading::right_end:
        xr = 1.0 - dL;
        break;
      case Loading::left_end:
        xl = dL;
        break;
    }
    rod_.set_ends(xl, 0.0, xr, 0.0);
  }

  // Midpoint angle (rad, counter-clockwise from +x) and height of the middle node.
  void midpoint(const double* q, double& theta, double& h) const {
    const int m = (rod_.n_nodes() - 1) / 2;  // node index; extended index m + 1
    double xa, ya, xb, yb, xc, yc;
    rod_.node(q, m, xa, ya);
    rod_.node(q, m + 1, xb, yb);
    rod_.node(q, m + 2, xc, yc);
    const double l0 = std::hypot(xb - xa, yb - ya), l1 = std::hypot(xc - xb, yc - yb);
    const double tx = (xb - xa) / l0 + (xc - xb) / l1, ty = (yb - ya) / l0 + (yc - yb) / l1;
    theta = std::atan2(ty, tx);
    h = yb;
  }

  // Shallow-arch inverted shape at mu as the initial guess for Newton (x uniform on the chord).
  std::vector<double> inverted_guess(double mu) {
    set_ends_for_mu(mu);
    const double tau = shallow_inverted_tau(mu);
    const double c = 1.0 / (tau * std::sin(0.5 * tau)), a = -c * std::cos(0.5 * tau);
    // antisymmetric part for the imperfection (slopes alpha dalpha/2 at both ends, same tau):
    // W_A = b xi + d sin(tau xi), W_A(1/2) = 0, W_A'(1/2) = 1
    const double den = tau * std::cos(0.5 * tau) - 2.0 * std::sin(0.5 * tau);
    const double d = std::fabs(den) > 1e-3 ? 1.0 / den : 0.0, b = -2.0 * d * std::sin(0.5 * tau);
    const double amp_a = 0.5 * cfg_.alpha * cfg_.dalpha;
    const int N = rod_.n_nodes();
    std::vector<double> q(n_);
    const double xl = rod_.x_left(), xr = rod_.x_right();
    for (int i = 1; i <= N - 2; ++i) {
      const double s = static_cast<double>(i) / (N - 1), xi = s - 0.5;
      q[2 * (i - 1)] = xl + (xr - xl) * s;
      q[2 * (i - 1) + 1] = cfg_.alpha * (a + c * std::cos(tau * xi)) + amp_a * (b * xi + d * std::sin(tau * xi));
    }
    return q;
  }

  // Shallow-arch natural shape at mu (mu > 1/6: compressed natural branch, tau in (0, 2 pi)).
  std::vector<double> natural_guess(double mu) {
    set_ends_for_mu(mu);
    if (!(mu > 1.0 / 6.0 + 1e-9))
      throw std::invalid_argument("the natural-state initial guess needs mu > 1/6 (compressed natural branch)");
    double lo = 1e-6, hi = 2 * pi - 1e-9;  // mu increasing on (0, 2 pi)
    for (int it = 0; it < 200; ++it) {
      const double m = 0.5 * (lo + hi);
      if (shallow_mu(m) < mu)
        lo = m;
      else
        hi = m;
    }
    const double tau = 0.5 * (lo + hi);
    const double c = 1.0 / (tau * std::sin(0.5 * tau)), a = -c * std::cos(0.5 * tau);
    const int N = rod_.n_nodes();
    std::vector<double> q(n_);
    const double xl = rod_.x_left(), xr = rod_.x_right();
    for (int i = 1; i <= N - 2; ++i) {
      const double s = static_cast<double>(i) / (N - 1), xi = s - 0.5;
      q[2 * (i - 1)] = xl + (xr - xl) * s;
      q[2 * (i - 1) + 1] = cfg_.alpha * (a + c * std::cos(tau * xi));
    }
    return q;
  }

  // Newton on grad E(q) = 0 at the current ends, with backtracking on |grad E|.
  // Returns the final |grad E|_inf; iterations in *iters. Throws std::runtime_error if it does
  // not converge (a kink or a singular Hessian included).
  [[nodiscard]] double static_solve(std::vector<double>& q, int* iters = nullptr, int max_iter = 100) {
    std::vector<double> g(n_), dq(n_), qt(n_), gt(n_);
    BandMatrix A(n_, KD, KD);
    if (!rod_.gradient(q.data(), g.data())) throw std::runtime_error("static solve: kinked initial guess");
    double res = inf_norm(g);
    int it = 0;
    for (; it < max_iter; ++it) {
      A.zero();
      if (!rod_.hessian(q.data(), [&](int i, int j, double v) { A.add(i, j, v); }))
        throw std::runtime_error("static solve: kinked configuration (a turning angle reached 0.95 pi)");
      const LuStatus lu = A.factor();
      if (!lu.ok) throw std::runtime_error(lu_failure("static solve: singular Hessian", lu));
      for (int j = 0; j < n_; ++j) dq[j] = -g[j];
      A.solve(dq.data());
      double lam = 1.0, rt = 0.0;
      bool ok = false;
      for (int ls = 0; ls < 30; ++ls) {
        for (int j = 0; j < n_; ++j) qt[j] = q[j] + lam * dq[j];
        if (rod_.gradient(qt.data(), gt.data())) {
          rt = inf_norm(gt);
          if (std::isfinite(rt) && (rt < res || rt < 1e-12)) {
            ok = true;
            break;
          }
        }
        lam *= 0.5;
      }
      const double step = lam * inf_norm(dq);
      if (!ok) break;  // no decrease possible: at the round-off floor
      q.swap(qt);
      g.swap(gt);
      res = rt;
      if (step < 1e-15 || res < 1e-13) {
        ++it;
        break;
      }
    }
    if (iters) *iters = it;
    const double tol = static_tolerance();
    if (!(res <= tol)) {
      std::ostringstream os;
      os << "static solve did not reach the residual |grad E|_inf <= " << tol << " (got " << res
         << " after " << it << " Newton iterations)";
      throw std::runtime_error(os.str());
    }
    return res;
  }

  // Globalised Newton for a local minimum of E (used when static_solve stalls): the Hessian is
  // shifted by sigma I until positive definite (inertia from LDL^T; sigma from 1e-8 max|H_ii|,
  // times 4), and the step is accepted by an Armijo decrease of E, or, where E no longer
  // resolves the decrease (round-off of the stiff stretching energy), by a decrease of |grad E|_2
  // at an E not above E_0 + 1e-12 |E_0|. The |grad E|_inf merit of static_solve can stall far
  // from the solution on coarse meshes (the Newton direction need not decrease the max norm, and
  // a stiff axial correction then blocks every step); a descent direction of E cannot stall.
  // Ends with static_solve's polish to the residual tolerance. Throws std::runtime_error.
  [[nodiscard]] double descent_solve(std::vector<double>& q, int* iters = nullptr, int max_iter = 200) {
    std::vector<double> g(n_), dq(n_), qt(n_), gt(n_), ab, shifted;
    BandMatrix A(n_, KD, KD);
    auto total = [&](const std::vector<double>& x, double& E) {
      Energies e;
      if (!rod_.energy(x.data(), e)) return false;
      E = e.bending + e.stretching;
      return std::isfinite(E);
    };
    auto l2 = [](const std::vector<double>& x) {
      double s = 0.0;
      for (double v : x) s += v * v;
      return std::sqrt(s);
    };
    double E0 = 0.0;
    if (!total(q, E0) || !rod_.gradient(q.data(), g.data()))
      throw std::runtime_error("static solve: kinked initial guess");
    const double tol = static_tolerance();
    int it = 0;
    for (; it < max_iter && inf_norm(g) > tol; ++it) {
      if (!rod_.hessian_upper_band(q.data(), ab))
        throw std::runtime_error("static solve: kinked configuration (a turning angle reached 0.95 pi)");
      double dmax = 0.0;
      for (int j = 0; j < n_; ++j) dmax = std::max(dmax, std::fabs(ab[static_cast<std::size_t>(KD) * n_ + j]));
      double sigma = 0.0;
      for (int k = 0;; ++k) {
        shifted = ab;
        for (int j = 0; j < n_; ++j) shifted[static_cast<std::size_t>(KD) * n_ + j] += sigma;
        if (band_negative_count(shifted, n_, KD) == 0) break;
        if (k > 80) throw std::runtime_error("static solve: no positive definite shift of the Hessian");
        sigma = (sigma == 0.0) ? 1e-8 * dmax : 4.0 * sigma;
      }
      A.zero();
      for (int j = 0; j < n_; ++j)
        for (int d = 0; d <= KD && j - d >= 0; ++d) {
          const double v = shifted[static_cast<std::size_t>(KD - d) * n_ + j];
          A.add(j - d, j, v);
          if (d > 0) A.add(j, j - d, v);
        }
      const LuStatus lu = A.factor();
      if (!lu.ok) throw std::runtime_error(lu_failure("static solve: singular shifted Hessian", lu));
      for (int j = 0; j < n_; ++j) dq[j] = -g[j];
      A.solve(dq.data());
      double slope = 0.0;
      for (int j = 0; j < n_; ++j) slope += g[j] * dq[j];
      const double g2 = l2(g);
      double lam = 1.0, Et = 0.0;
      bool ok = false;
      for (int ls = 0; ls < 50 && !ok; ++ls, lam *= 0.5) {
        for (int j = 0; j < n_; ++j) qt[j] = q[j] + lam * dq[j];
        if (!total(qt, Et) || !rod_.gradient(qt.data(), gt.data())) continue;
        ok = Et <= E0 + 1e-4 * lam * slope || (Et <= E0 + 1e-12 * std::fabs(E0) && l2(gt) < g2);
      }
      if (!ok) break;  // no decrease possible: at the round-off floor
      q.swap(qt);
      g.swap(gt);
      E0 = Et;
    }
    int polish = 0;
    const double res = static_solve(q, &polish);
    if (iters) *iters = it + polish;
    return res;
  }

  // Required |grad E|_inf (B/L^2): static_tol plus the round-off floor of the stretching forces,
  // 64 eps EA / ell (positions are O(L), so each edge length carries an absolute error ~ eps L).
  double static_tolerance() const {
    return cfg_.static_tol + 64.0 * std::numeric_limits<double>::epsilon() * rod_.EA() / rod_.ell();
  }

  // Number of negative eigenvalues of the static Hessian at q (-1 if undetermined: a kink, or a
  // zero pivot in its LDL^T).
  [[nodiscard]] int negative_count(const std::vector<double>& q) const {
    std::vector<double> ab;
    if (!rod_.hessian_upper_band(q.data(), ab)) return -1;
    return band_negative_count(ab, n_, KD);
  }

  // Body force (B/L^3, +x) at time t: on for force_start < t <= force_start + force_duration.
  double body_force(double t) const {
    if (cfg_.force == 0.0 || cfg_.force_duration <= 0.0) return 0.0;
    return (t > cfg_.force_start && t <= cfg_.force_start + cfg_.force_duration) ? cfg_.force : 0.0;
  }

  // The inverted equilibrium at mu0 (throws with a message if it does not exist or is unstable).
  std::vector<double> prepare_inverted(ArchResult& res) {
    if (branch() == Branch::natural) {
      std::vector<double> q = natural_guess(cfg_.mu0);
      int its = 0;
      res.static_residual = static_solve(q, &its);
      res.static_iterations = its;
      midpoint(q.data(), res.theta0, res.h0);
      if (!(res.h0 > 0)) throw std::runtime_error("natural-state Newton converged to a state with h <= 0");
      return q;
    }
    std::vector<double> q = inverted_guess(cfg_.mu0);
    int its = 0;
    try {
      try {
        try {
          res.static_residual = static_solve(q, &its);
        } catch (const std::runtime_error&) {
          // second try: the energy-descent Newton from the same guess
          q = inverted_guess(cfg_.mu0);
          res.static_residual = descent_solve(q, &its);
        }
      } catch (const std::runtime_error&) {
        // fallback: continuation in the imperfection from the symmetric clamps
        const double al = rod_.angle_left(), ar = rod_.angle_right();
        const double am = 0.5 * (al - ar);
        rod_.set_angles(am, -am);
        const double keep = cfg_.dalpha;
        cfg_.dalpha = 0.0;
        q = inverted_guess(cfg_.mu0);
        cfg_.dalpha = keep;
        res.static_residual = descent_solve(q, &its);
        const int nsub = 16;
        for (int k = 1; k <= nsub; ++k) {
          const double f = static_cast<double>(k) / nsub;
          rod_.set_angles(am + f * (al - am), -am + f * (ar + am));
          res.static_residual = static_solve(q, &its);
        }
      }
    } catch (const std::runtime_error& e) {
      std::ostringstream os;
      os << "no inverted equilibrium found at mu0 = " << cfg_.mu0 << " (" << e.what()
         << "): mu0 is below the fold of the inverted branch (mu* = 0.24705 for small alpha, dalpha = 0 and a "
            "fine mesh; an imperfection raises it), or too close to it";
      throw std::invalid_argument(os.str());
    }
    res.static_iterations = its;
    double th, h;
    midpoint(q.data(), th, h);
    if (!(h < 0)) {
      std::ostringstream os;
      os << "no inverted equilibrium found at mu0 = " << cfg_.mu0
         << " (Newton from the shallow-arch inverted shape converged to h = " << h
         << " >= 0): mu0 is below the fold of the inverted branch for these clamp angles";
      throw std::invalid_argument(os.str());
    }
    const int neg = negative_count(q);
    if (neg < 0) {
      std::ostringstream os;
      os << "the stability of the inverted equilibrium at mu0 = " << cfg_.mu0
         << " is undetermined (a zero pivot in the LDL^T factorisation of its Hessian: mu0 is at a "
            "bifurcation); move mu0 off it";
      throw std::invalid_argument(os.str());
    }
    if (neg != 0) {
      std::ostringstream os;
      os << "the inverted equilibrium at mu0 = " << cfg_.mu0 << " is not stable (" << neg
         << " negative Hessian eigenvalue(s)): start above the asymmetric bifurcation, mu_c ~ 1/4";
      throw std::invalid_argument(os.str());
    }
    res.theta0 = th;
    res.h0 = h;
    return q;
  }

  // One implicit step from (q, v, a) at t to t + dt; anything but StepStatus::converged is a
  // Newton failure (q, v, a are then meaningless).
  [[nodiscard]] StepStatus step(const std::vector<double>& q0, const std::vector<double>& v0,
                                const std::vector<double>& a0, double t, double dt, std::vector<double>& q,
                                std::vector<double>& v, std::vector<double>& a, long& newton_its) {
    const double m = rod_.node_mass(), c = cfg_.damping;
    const bool nm = scheme() == Scheme::newmark;
    set_ends_for_mu(mu_at(t + dt));
    const double f = body_force(t + dt) * rod_.ell();  // nodal force (Voronoi length ell)
    // predictor: constant acceleration
    for (int j = 0; j < n_; ++j) q[j] = q0[j] + dt * v0[j] + 0.5 * dt * dt * a0[j];
    std::vector<double>& g = g_;
    std::vector<double>& r = r_;
    g.resize(n_);
    r.resize(n_);
    const double ca = nm ? 4.0 / (dt * dt) : 1.0 / (dt * dt);  // d a_{n+1} / d q
    const double cv = nm ? 2.0 / dt : 1.0 / dt;                 // d v_{n+1} / d q
    // Newton's method; convergence: the correction, or the next correction predicted from the
    // quadratic convergence (|dq_k| rho^2, rho = |dq_k| / |dq_{k-1}| < 0.1), is below
    // atol + rtol |q - q_n|. (A simplified Newton with the matrix of the first iteration
    // contracts by only 0.1-0.3 per iteration here: the stiff axial waves change the edges'
    // tensions within a step; measured, it costs more than it saves.)
    double prev = std::numeric_limits<double>::infinity();
    const double diag = m * (ca + c * cv);
    for (int it = 0; it < cfg_.max_newton; ++it) {
      ++newton_its;
      for (int j = 0; j < n_; ++j) {
        if (nm) {
          a[j] = ca * (q[j] - q0[j] - dt * v0[j]) - a0[j];
          v[j] = v0[j] + 0.5 * dt * (a0[j] + a[j]);
        } else {
          v[j] = (q[j] - q0[j]) / dt;
          a[j] = (v[j] - v0[j]) / dt;
        }
      }
      if (!rod_.gradient(q.data(), g.data())) return StepStatus::kinked;
      for (int j = 0; j < n_; ++j) r[j] = -(m * a[j] + g[j] + c * m * v[j] - ((j % 2 == 0) ? f : 0.0));
      J_.zero();
      for (int j = 0; j < n_; ++j) J_.add(j, j, diag);
      if (!rod_.hessian(q.data(), [&](int i, int k, double val) { J_.add(i, k, val); }))
        return StepStatus::kinked;
      if (!J_.factor().ok) return StepStatus::singular_jacobian;
      J_.solve(r.data());
      double dn = 0.0, inc = 0.0;
      for (int j = 0; j < n_; ++j) {
        q[j] += r[j];
        dn = std::max(dn, std::fabs(r[j]));
        inc = std::max(inc, std::fabs(q[j] - q0[j]));
      }
      if (!std::isfinite(dn)) return StepStatus::not_finite;
      const double tol = cfg_.newton_atol + cfg_.newton_rtol * inc;
      const double rho = dn / prev;
      // converged; or stagnating at the round-off floor (|dq| no longer halves but is below
      // 1e3 newton_atol): accept as well
      const bool stagnant = it >= 2 && dn > 0.5 * prev && dn < 1e3 * cfg_.newton_atol;
      const bool contracted = it >= 1 && rho < 0.1 && rho * rho * dn <= tol;
      if (dn <= tol || contracted || stagnant) {
        for (int j = 0; j < n_; ++j) {
          if (nm) {
            a[j] = ca * (q[j] - q0[j] - dt * v0[j]) - a0[j];
            v[j] = v0[j] + 0.5 * dt * (a0[j] + a[j]);
          } else {
            v[j] = (q[j] - q0[j]) / dt;
            a[j] = (v[j] - v0[j]) / dt;
          }
        }
        return StepStatus::converged;
      }
      if (it >= 3 && rho > 0.5) return StepStatus::not_converging;  // reject
      prev = dn;
    }
    return StepStatus::max_iterations;
  }

  // Acceleration from the equation of motion at (q, v, t) (used for a_0).
  void acceleration(const std::vector<double>& q, const std::vector<double>& v, double t, std::vector<double>& a) {
    set_ends_for_mu(mu_at(t));
    std::vector<double> g(n_);
    if (!rod_.gradient(q.data(), g.data())) throw std::runtime_error("kinked state");
    const double m = rod_.node_mass(), f = body_force(t) * rod_.ell();
    for (int j = 0; j < n_; ++j) a[j] = (-g[j] - cfg_.damping * m * v[j] + ((j % 2 == 0) ? f : 0.0)) / m;
  }

  void record(ArchResult& res, const std::vector<double>& q, const std::vector<double>& v, double t, double work) {
    set_ends_for_mu(mu_at(t));
    Energies e;
    if (!rod_.energy(q.data(), e)) {
      std::ostringstream os;
      os << "energy undefined at t = " << t << " (mu = " << mu_at(t)
         << "): kinked configuration (a turning angle reached 0.95 pi) or a non-finite energy";
      throw std::runtime_error(os.str());
    }
    double ek = 0.0;
    for (int j = 0; j < n_; ++j) ek += 0.5 * rod_.node_mass() * v[j] * v[j];
    double th, h;
    midpoint(q.data(), th, h);
    res.t.push_back(t);
    res.mu.push_back(mu_at(t));
    res.theta.push_back(th);
    res.h.push_back(h);
    res.e_kin.push_back(ek);
    res.e_bend.push_back(e.bending);
    res.e_stretch.push_back(e.stretching);
    res.work.push_back(work);
  }

  void record_shape(ArchResult& res, const std::vector<double>& q, double t) {
    set_ends_for_mu(mu_at(t));
    const int N = rod_.n_nodes();
    const std::size_t off = res.shapes.size();
    res.shapes.resize(off + 2 * N);
    rod_.positions(q.data(), res.shapes.data() + off);
    res.shape_t.push_back(t);
  }

  // The whole experiment: inverted state at mu0, then unloading.
  ArchResult run() {
    ArchResult res;
    std::vector<double> q = prepare_inverted(res);
    std::vector<double> v(n_, 0.0), a(n_, 0.0);
    if (!cfg_.v0.empty()) {
      if (static_cast<int>(cfg_.v0.size()) != n_)
        throw std::invalid_argument("v0 must have 2 (n_nodes - 2) entries (got " + std::to_string(cfg_.v0.size()) + ")");
      v = cfg_.v0;
    }
    res.q0.resize(2 * rod_.n_nodes());
    set_ends_for_mu(cfg_.mu0);
    rod_.positions(q.data(), res.q0.data());
    integrate(q, v, a, res);
    return res;
  }

  // Time loop from (q, v) at t = 0 (ends set from mu_at). Exposed for tests (free vibration).
  void integrate(std::vector<double>& q, std::vector<double>& v, std::vector<double>& a, ArchResult& res) {
    std::vector<double> shape_times = cfg_.shape_times;
    std::sort(shape_times.begin(), shape_times.end());
    std::size_t next_shape = 0;
    double t = 0.0, work = 0.0;
    acceleration(q, v, t, a);
    while (next_shape < shape_times.size() && shape_times[next_shape] <= 0.0) record_shape(res, q, shape_times[next_shape++]);
    record(res, q, v, t, work);
    std::vector<double> qn(n_), vn(n_), an(n_);
    const double dt0 = cfg_.dt;
    double dt = dt0;
    res.min_dt = dt0;
    double th_prev, h_prev;
    midpoint(q.data(), th_prev, h_prev);
    double t_stop = cfg_.t_end;
    long count = 0;
    const double fs = cfg_.force_start, fe = cfg_.force_start + cfg_.force_duration;
    const bool pulse = cfg_.force != 0.0 && cfg_.force_duration > 0.0;
    while (t < t_stop - 1e-14) {
      // land exactly on events: end of run, pulse edges, shape instants
      double target = t + dt;
      auto clip = [&](double ev) {
        if (ev > t + 1e-14 && ev < target + 0.01 * dt) target = ev;
      };
      clip(t_stop);
      if (pulse) {
        clip(fs);
        clip(fe);
      }
      if (next_shape < shape_times.size()) clip(shape_times[next_shape]);
      double h = target - t;
      int halvings = 0;
      while (true) {
        const StepStatus st = step(q, v, a, t, h, qn, vn, an, res.newton_iterations);
        if (st == StepStatus::converged) break;
        ++res.rejected;
        if (++halvings > cfg_.max_halvings) {
          std::ostringstream os;
          os << "time step failed: Newton did not converge at t = " << t << " (mu = " << mu_at(t)
             << ") even with dt = " << h << " after " << cfg_.max_halvings
             << " halvings (last attempt: " << describe(st) << ")";
          throw std::runtime_error(os.str());
        }
        h *= 0.5;
      }
      res.min_dt = std::min(res.min_dt, h);
      // work of the body force over the step (trapezoid in force, exact in displacement)
      {
        const double f0 = body_force(t) * rod_.ell(), f1 = body_force(t + h) * rod_.ell();
        for (int j = 0; j < n_; j += 2) work += 0.5 * (f0 + f1) * (qn[j] - q[j]);
      }
      const double t_new = t + h;
      q.swap(qn);
      v.swap(vn);
      a.swap(an);
      t = t_new;
      ++res.steps;
      dt = (halvings > 0) ? h : std::min(dt0, 2.0 * dt);  // retry halved, then grow back
      double th, hm;
      midpoint(q.data(), th, hm);
      if (!res.snapped && h_prev < 0.0 && hm >= 0.0) {
        res.snapped = true;
        res.t_snap = t - h + h * (-h_prev) / (hm - h_prev);
        if (cfg_.t_after_snap >= 0.0) t_stop = std::min(cfg_.t_end, res.t_snap + cfg_.t_after_snap);
      }
      h_prev = hm;
      while (next_shape < shape_times.size() && shape_times[next_shape] <= t + 1e-12) record_shape(res, q, shape_times[next_shape++]);
      if (++count % cfg_.record_every == 0 || t >= t_stop - 1e-14) record(res, q, v, t, work);
      if (!std::isfinite(th) || !std::isfinite(hm)) throw std::runtime_error("non-finite state");
    }
  }

  ArchConfig& config() { return cfg_; }

 private:
  static double inf_norm(const std::vector<double>& x) {
    double s = 0.0;
    for (double v : x) s = std::max(s, std::fabs(v));
    return s;
  }

  ArchConfig cfg_;
  Rod rod_;
  int n_;
  BandMatrix J_;
  std::vector<double> g_, r_;
};

}  // namespace vmt::rod
