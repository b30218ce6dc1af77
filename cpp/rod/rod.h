// Planar discrete elastic rod (Bergou et al. 2008/2010 restricted to the plane): N nodes, N-1
// edges of rest length ell = L/(N-1), stretching energy (EA/2) (|e| - ell)^2 / ell per edge and
// bending energy B kappa_i^2 / (2 w_i) at every node, with the discrete curvature
// kappa_i = 2 tan(phi_i / 2) (phi_i the turning angle between the edges meeting at node i).
//
// Units: nondimensional, L = 1, B = 1, rho*A = 1 (so EA = 1 / extensibility, with
// extensibility = B / (EA L^2)); lengths in units of L, forces in B/L^2, time in L^2 sqrt(rhoA/B).
//
// Clamps: both end nodes (0 and N-1) are prescribed; each clamp direction is imposed by a ghost
// node OUTSIDE the free span, x_{-1} = x_0 - ell t_L and x_N = x_{N-1} + ell t_R, where
// t = (cos a, sin a) with a the tangent angle of the rod at that end, counter-clockwise from +x.
// The whole length L is free. The end nodes carry half a Voronoi length, w_0 = w_{N-1} = ell/2
// (interior nodes w_i = ell), which is the second-order-accurate weight (it reproduces the
// central-difference ghost-point scheme for the clamped Euler beam).
//
// Degrees of freedom: the 2(N-2) coordinates of the interior nodes 1..N-2, ordered
// (x_1, y_1, x_2, y_2, ...). The bending stencil couples nodes i-1, i, i+1, so the Hessian has
// half-bandwidth KD = 5 in this ordering.
#pragma once

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "banded.h"
#include "common/constants.h"

namespace vmt::rod {

constexpr int KD = 5;  // half-bandwidth of the Hessian in the dof ordering above

struct Energies {
  double bending = 0.0;
  double stretching = 0.0;
};

class Rod {
 public:
  Rod(int n_nodes, double extensibility, double angle_left, double angle_right)
      : N_(n_nodes), angle_left_(angle_left), angle_right_(angle_right) {
    if (n_nodes < 5) throw std::invalid_argument("n_nodes must be an integer >= 5 (got " + std::to_string(n_nodes) + ")");
    if (!(extensibility > 0.0) || !std::isfinite(extensibility))
      throw std::invalid_argument("extensibility must be a finite number > 0 (got " + std::to_string(extensibility) + ")");
    if (!(std::fabs(angle_left) < pi / 2) || !(std::fabs(angle_right) < pi / 2))
      throw std::invalid_argument("clamp tangent angles must lie in (-pi/2, pi/2)");
    ell_ = 1.0 / (N_ - 1);
    EA_ = 1.0 / extensibility;
    cache_angles();
    X_.assign(2 * static_cast<std::size_t>(N_ + 2), 0.0);
    set_ends(0.0, 0.0, 1.0, 0.0);
  }

  int n_nodes() const { return N_; }
  int ndof() const { return 2 * (N_ - 2); }
  double ell() const { return ell_; }
  double EA() const { return EA_; }
  double angle_left() const { return angle_left_; }
  double angle_right() const { return angle_right_; }

  void set_angles(double angle_left, double angle_right) {
    angle_left_ = angle_left;
    angle_right_ = angle_right;
    cache_angles();
  }

  void set_ends(double xl, double yl, double xr, double yr) {
    xl_ = xl;
    yl_ = yl;
    xr_ = xr;
    yr_ = yr;
  }
  double x_left() const { return xl_; }
  double x_right() const { return xr_; }

  // Lumped mass of one interior node (rho A = 1): ell.
  double node_mass() const { return ell_; }

  // Position of extended node k = 0..N+1 (k = 0 and N+1 are the ghosts; node i is k = i + 1).
  void node(const double* q, int k, double& x, double& y) const {
    if (k == 0) {
      x = xl_ - ell_ * cl_;
      y = yl_ - ell_ * sl_;
    } else if (k == 1) {
      x = xl_;
      y = yl_;
    } else if (k == N_) {
      x = xr_;
      y = yr_;
    } else if (k == N_ + 1) {
      x = xr_ + ell_ * cr_;
      y = yr_ + ell_ * sr_;
    } else {
      x = q[2 * (k - 2)];
      y = q[2 * (k - 2) + 1];
    }
  }
  // All N + 2 extended node positions (ghosts included) in the internal buffer, x then y per
  // node; every energy, gradient and Hessian evaluation reads from it (one pass over q).
  const double* gather(const double* q) const {
    double* X = X_.data();
    X[0] = xl_ - ell_ * cl_;
    X[1] = yl_ - ell_ * sl_;
    X[2] = xl_;
    X[3] = yl_;
    const int n = ndof();
    for (int j = 0; j < n; ++j) X[4 + j] = q[j];
    X[2 * N_] = xr_;
    X[2 * N_ + 1] = yr_;
    X[2 * N_ + 2] = xr_ + ell_ * cr_;
    X[2 * N_ + 3] = yr_ + ell_ * sr_;
    return X;
  }

  // dof index of extended node k (x component), or -1 if the node is prescribed.
  int dof(int k) const { return (k >= 2 && k <= N_ - 1) ? 2 * (k - 2) : -1; }

  // All N node positions (x0, y0, x1, y1, ...).
  void positions(const double* q, double* out) const {
    for (int i = 0; i < N_; ++i) node(q, i + 1, out[2 * i], out[2 * i + 1]);
  }

  // Energies; returns false if a turning angle reaches 0.95 pi (kappa ~ infinite) or an energy
  // is not finite (e is then incomplete).
  [[nodiscard]] bool energy(const double* q, Energies& e) const {
    e = Energies{};
    const double* X = gather(q);
    for (int i = 0; i + 1 < N_; ++i) {
      const double x0 = X[2 * i + 2], y0 = X[2 * i + 3], x1 = X[2 * i + 4], y1 = X[2 * i + 5];
      const double r = std::hypot(x1 - x0, y1 - y0);
      e.stretching += 0.5 * EA_ * (r - ell_) * (r - ell_) / ell_;
    }
    for (int i = 0; i < N_; ++i) {
      double k;
      if (!curvature_at(X, i, k)) return false;
      e.bending += 0.5 * k * k / weight(i);
    }
    return std::isfinite(e.bending) && std::isfinite(e.stretching);
  }

  // Discrete curvature 2 tan(phi/2) at node i (signed: positive turning counter-clockwise).
  // Returns false if |phi| >= 0.95 pi (a kink).
  [[nodiscard]] bool curvature(const double* q, int i, double& kappa) const {
    return curvature_at(gather(q), i, kappa);
  }
  [[nodiscard]] bool curvature_at(const double* X, int i, double& kappa) const {
    const double xa = X[2 * i], ya = X[2 * i + 1], xb = X[2 * i + 2], yb = X[2 * i + 3];
    const double xc = X[2 * i + 4], yc = X[2 * i + 5];
    const double e0x = xb - xa, e0y = yb - ya, e1x = xc - xb, e1y = yc - yb;
    const double cr = e0x * e1y - e0y * e1x, dt = e0x * e1x + e0y * e1y;
    const double phi = std::atan2(cr, dt);
    if (!(std::fabs(phi) < 0.95 * pi)) return false;
    kappa = 2.0 * std::tan(0.5 * phi);
    return true;
  }

  // Gradient of the elastic energy w.r.t. the dofs (size ndof). Returns false on a kink.
  [[nodiscard]] bool gradient(const double* q, double* g) const {
    const int n = ndof();
    for (int j = 0; j < n; ++j) g[j] = 0.0;
    const double* X = gather(q);
    for (int i = 0; i + 1 < N_; ++i) {
      const double x0 = X[2 * i + 2], y0 = X[2 * i + 3], x1 = X[2 * i + 4], y1 = X[2 * i + 5];
      const double ex = x1 - x0, ey = y1 - y0, r = std::hypot(ex, ey);
      const double c = EA_ * (r - ell_) / (ell_ * r);
      const int d0 = dof(i + 1), d1 = dof(i + 2);
      if (d0 >= 0) {
        g[d0] -= c * ex;
        g[d0 + 1] -= c * ey;
      }
      if (d1 >= 0) {
        g[d1] += c * ex;
        g[d1 + 1] += c * ey;
      }
    }
    for (int i = 0; i < N_; ++i) {
      double loc[6];
      if (!bending_local(X, i, loc, nullptr)) return false;
      for (int a = 0; a < 3; ++a) {
        const int d = dof(i + a);
        if (d < 0) continue;
        g[d] += loc[2 * a];
        g[d + 1] += loc[2 * a + 1];
      }
    }
    return true;
  }

  // Hessian: calls add(i, j, value) for every (dof i, dof j) contribution, both triangles.
  // Returns false on a kink (the contributions added so far are then incomplete).
  template <class Add>
  [[nodiscard]] bool hessian(const double* q, Add&& add) const {
    const double* X = gather(q);
    for (int i = 0; i + 1 < N_; ++i) {
      const double x0 = X[2 * i + 2], y0 = X[2 * i + 3], x1 = X[2 * i + 4], y1 = X[2 * i + 5];
      const double ex = x1 - x0, ey = y1 - y0, r2 = ex * ex + ey * ey, r = std::sqrt(r2);
      const double k = EA_ / ell_, s = 1.0 - ell_ / r;
      double H[2][2];
      H[0][0] = k * (ex * ex / r2 + s * (1.0 - ex * ex / r2));
      H[1][1] = k * (ey * ey / r2 + s * (1.0 - ey * ey / r2));
      H[0][1] = H[1][0] = k * (ex * ey / r2) * (1.0 - s);
      const int d[2] = {dof(i + 1), dof(i + 2)};
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
          if (d[a] < 0 || d[b] < 0) continue;
          const double sg = (a == b) ? 1.0 : -1.0;
          for (int u = 0; u < 2; ++u)
            for (int v = 0; v < 2; ++v) add(d[a] + u, d[b] + v, sg * H[u][v]);
        }
    }
    for (int i = 0; i < N_; ++i) {
      double gl[6], hl[36];
      if (!bending_local(X, i, gl, hl)) return false;
      for (int a = 0; a < 3; ++a) {
        const int da = dof(i + a);
        if (da < 0) continue;
        for (int b = 0; b < 3; ++b) {
          const int db = dof(i + b);
          if (db < 0) continue;
          for (int u = 0; u < 2; ++u)
            for (int v = 0; v < 2; ++v) add(da + u, db + v, hl[(2 * a + u) * 6 + 2 * b + v]);
        }
      }
    }
    return true;
  }

  // Upper band of the Hessian in LAPACK/scipy order: ab[(KD - d) * n + j] = H(j - d, j).
  // Returns false on a kink (ab is then incomplete).
  [[nodiscard]] bool hessian_upper_band(const double* q, std::vector<double>& ab) const {
    const int n = ndof();
    ab.assign(static_cast<std::size_t>(KD + 1) * n, 0.0);
    return hessian(q, [&](int i, int j, double v) {
      if (i <= j) ab[static_cast<std::size_t>(KD - (j - i)) * n + j] += v;
    });
  }

 private:
  double weight(int i) const { return (i == 0 || i == N_ - 1) ? 0.5 * ell_ : ell_; }

  // Local gradient (6) and optionally Hessian (6x6, row-major) of the bending energy at node i
  // w.r.t. (x_{i-1}, y_{i-1}, x_i, y_i, x_{i+1}, y_{i+1}) (extended indices i, i+1, i+2).
  // X is the gathered extended-node array (gather()).
  [[nodiscard]] bool bending_local(const double* X, int i, double* g, double* h) const {
    const double xa = X[2 * i], ya = X[2 * i + 1], xb = X[2 * i + 2], yb = X[2 * i + 3];
    const double xc = X[2 * i + 4], yc = X[2 * i + 5];
    const double e0x = xb - xa, e0y = yb - ya, e1x = xc - xb, e1y = yc - yb;
    const double cr = e0x * e1y - e0y * e1x, dt = e0x * e1x + e0y * e1y;
    const double phi = std::atan2(cr, dt);
    if (!(std::fabs(phi) < 0.95 * pi)) return false;
    const double kappa = 2.0 * std::tan(0.5 * phi);
    const double w = weight(i);
    const double c1 = 1.0 + 0.25 * kappa * kappa;  // d kappa / d phi
    const double Ep = kappa * c1 / w;               // dE/dphi (B = 1)
    const double Epp = c1 * (1.0 + 0.75 * kappa * kappa) / w;
    const double r0 = e0x * e0x + e0y * e0y, r1 = e1x * e1x + e1y * e1y;
    // dphi/de1 = (-e1y, e1x)/|e1|^2, dphi/de0 = -(-e0y, e0x)/|e0|^2
    const double p1x = -e1y / r1, p1y = e1x / r1;
    const double p0x = e0y / r0, p0y = -e0x / r0;
    // dphi/dx for the three nodes: x_{i-1}: -dphi/de0; x_i: dphi/de0 - dphi/de1; x_{i+1}: dphi/de1
    const double dp[6] = {-p0x, -p0y, p0x - p1x, p0y - p1y, p1x, p1y};
    for (int a = 0; a < 6; ++a) g[a] = Ep * dp[a];
    if (h == nullptr) return true;
    // d2 theta/de2 for an edge e: [[2 ex ey, ey^2 - ex^2], [ey^2 - ex^2, -2 ex ey]] / |e|^4;
    // phi = theta(e1) - theta(e0).
    const double H1[2][2] = {{2 * e1x * e1y / (r1 * r1), (e1y * e1y - e1x * e1x) / (r1 * r1)},
                             {(e1y * e1y - e1x * e1x) / (r1 * r1), -2 * e1x * e1y / (r1 * r1)}};
    const double H0[2][2] = {{-2 * e0x * e0y / (r0 * r0), -(e0y * e0y - e0x * e0x) / (r0 * r0)},
                             {-(e0y * e0y - e0x * e0x) / (r0 * r0), 2 * e0x * e0y / (r0 * r0)}};
    // e0 = x_i - x_{i-1}: node coefficients (-1, 1, 0); e1 = x_{i+1} - x_i: (0, -1, 1).
    const double c0[3] = {-1.0, 1.0, 0.0}, cc1[3] = {0.0, -1.0, 1.0};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int u = 0; u < 2; ++u)
          for (int v = 0; v < 2; ++v) {
            const double d2 = c0[a] * c0[b] * H0[u][v] + cc1[a] * cc1[b] * H1[u][v];
            h[(2 * a + u) * 6 + 2 * b + v] = Epp * dp[2 * a + u] * dp[2 * b + v] + Ep * d2;
          }
    return true;
  }

  void cache_angles() {
    cl_ = std::cos(angle_left_);
    sl_ = std::sin(angle_left_);
    cr_ = std::cos(angle_right_);
    sr_ = std::sin(angle_right_);
  }

  int N_;
  double angle_left_, angle_right_;
  double cl_ = 1.0, sl_ = 0.0, cr_ = 1.0, sr_ = 0.0;  // cos/sin of the clamp angles
  mutable std::vector<double> X_;                     // gathered extended nodes (gather())
  double ell_ = 0.0, EA_ = 0.0;
  double xl_ = 0.0, yl_ = 0.0, xr_ = 1.0, yr_ = 0.0;
};

}  // namespace vmt::rod
