// Small banded linear algebra for the rod solver: a general band matrix with an LU
// factorisation with partial pivoting (as LAPACK's dgbtrf/dgbtrs), and the inertia of a
// symmetric band matrix from an LDL^T factorisation without pivoting (Sylvester's law).
// No third-party libraries.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace vmt::rod {

// Outcome of BandMatrix::factor(): success, or the first column without a usable pivot.
struct [[nodiscard]] LuStatus {
  bool ok = true;
  int column = -1;     // first column whose pivot is zero or not finite (ok == false)
  double pivot = 0.0;  // the largest candidate |a_ik| in that column
};

// Square n x n matrix with kl sub- and ku super-diagonals. Row-major band storage with room
// for the fill-in of partial pivoting: row i holds columns j in [i - kl, i + ku + kl].
class BandMatrix {
 public:
  BandMatrix() = default;
  BandMatrix(int n, int kl, int ku) { resize(n, kl, ku); }

  void resize(int n, int kl, int ku) {
    n_ = n;
    kl_ = kl;
    ku_ = ku;
    w_ = 2 * kl + ku + 1;
    a_.assign(static_cast<std::size_t>(n) * w_, 0.0);
    piv_.assign(n, 0);
    factored_ = false;
  }
  void zero() {
    std::fill(a_.begin(), a_.end(), 0.0);
    factored_ = false;
  }

  int n() const { return n_; }
  int kl() const { return kl_; }
  int ku() const { return ku_; }

  // Element (i, j), |i - j| inside the (fill-in extended) band.
  double& at(int i, int j) { return a_[static_cast<std::size_t>(i) * w_ + (j - i + kl_)]; }
  double at(int i, int j) const { return a_[static_cast<std::size_t>(i) * w_ + (j - i + kl_)]; }
  bool in_band(int i, int j) const { return j - i >= -kl_ && j - i <= ku_; }

  void add(int i, int j, double v) {
    at(i, j) += v;
    factored_ = false;
  }

  // In-place LU with partial pivoting. Fails (ok == false) if a pivot is exactly zero or not
  // finite; solve() may then not be called until a later factor() succeeds.
  LuStatus factor() {
    factored_ = false;
    const int n = n_;
    for (int k = 0; k < n; ++k) {
      const int last = std::min(n - 1, k + kl_);
      int p = k;
      double best = std::fabs(at(k, k));
      for (int i = k + 1; i <= last; ++i) {
        const double v = std::fabs(at(i, k));
        if (v > best) {
          best = v;
          p = i;
        }
      }
      piv_[k] = p;
      if (!(best > 0.0) || !std::isfinite(best)) return LuStatus{false, k, best};
      const int jmax = std::min(n - 1, k + ku_ + kl_);
      if (p != k) {
        for (int j = k; j <= jmax; ++j) std::swap(at(k, j), at(p, j));
      }
      const double inv = 1.0 / at(k, k);
      for (int i = k + 1; i <= last; ++i) {
        const double l = at(i, k) * inv;
        at(i, k) = l;
        if (l != 0.0) {
          for (int j = k + 1; j <= jmax; ++j) at(i, j) -= l * at(k, j);
        }
      }
    }
    factored_ = true;
    return LuStatus{};
  }

  // Solve A x = b in place after a successful factor() (std::logic_error otherwise).
  void solve(double* b) const {
    if (!factored_) throw std::logic_error("BandMatrix::solve called without a successful factor()");
    const int n = n_;
    for (int k = 0; k < n; ++k) {
      const int p = piv_[k];
      if (p != k) std::swap(b[k], b[p]);
      const int last = std::min(n - 1, k + kl_);
      for (int i = k + 1; i <= last; ++i) b[i] -= at(i, k) * b[k];
    }
    for (int k = n - 1; k >= 0; --k) {
      const int jmax = std::min(n - 1, k + ku_ + kl_);
      double s = b[k];
      for (int j = k + 1; j <= jmax; ++j) s -= at(k, j) * b[j];
      b[k] = s / at(k, k);
    }
  }

 private:
  int n_ = 0, kl_ = 0, ku_ = 0, w_ = 1;
  std::vector<double> a_;
  std::vector<int> piv_;
  bool factored_ = false;  // a_ holds the LU factors of a successful factor()
};

// Number of negative eigenvalues of a symmetric band matrix given by its upper band in LAPACK /
// scipy.linalg.eig_banded order (ab[(kd - d) * n + j] = A(j - d, j), d = 0..kd), from LDL^T
// without pivoting. Returns -1 if a pivot vanishes or is not finite (the count is then
// undetermined). Used to certify that an equilibrium is a local minimum (no negative pivot <=>
// positive definite).
[[nodiscard]] inline int band_negative_count(const std::vector<double>& ab, int n, int kd) {
  // Work on a dense band copy: L(i, j) for i - j <= kd stored in lower form.
  std::vector<double> lo(static_cast<std::size_t>(n) * (kd + 1), 0.0);
  auto L = [&](int i, int j) -> double& { return lo[static_cast<std::size_t>(j) * (kd + 1) + (i - j)]; };
  for (int j = 0; j < n; ++j)
    for (int d = 0; d <= kd && j + d < n; ++d) L(j + d, j) = ab[static_cast<std::size_t>(kd - d) * n + (j + d)];
  int neg = 0;
  std::vector<double> D(n);
  for (int j = 0; j < n; ++j) {
    double dj = L(j, j);
    for (int k = std::max(0, j - kd); k < j; ++k) dj -= L(j, k) * L(j, k) * D[k];
    if (!(std::fabs(dj) > 0.0) || !std::isfinite(dj)) return -1;
    D[j] = dj;
    if (dj < 0) ++neg;
    for (int i = j + 1; i <= std::min(n - 1, j + kd); ++i) {
      double s = L(i, j);
      for (int k = std::max(0, i - kd); k < j; ++k) s -= L(i, k) * L(j, k) * D[k];
      L(i, j) = s / dj;
    }
  }
  return neg;
}

}  // namespace vmt::rod
