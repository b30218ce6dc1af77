"""The critical equation in float64: a fundamental system in closed form and by quadrature.

Every solution of ψ'' = c − τ²ψ is ``c P + a E + b O`` with

* ``E(τ) = Γ(3/4) 2^{-1/2} |τ|^{1/2} J_{-1/4}(τ²/2)`` (even, E(0) = 1, E'(0) = 0) and
  ``O(τ) = Γ(5/4) 2^{1/2} sgn(τ) |τ|^{1/2} J_{1/4}(τ²/2)`` (odd, O(0) = 0, O'(0) = 1): the
  real basis of :mod:`asymptotics._basis`, here from SciPy's Bessel functions in float64
  (near τ = 0 from their power series); their Wronskian is 1;
* ``P`` the particular solution with P(0) = P'(0) = 0, by variation of parameters:
  ``P(τ) = O(τ) I_E(τ) − E(τ) I_O(τ)`` and ``P'(τ) = O'(τ) I_E(τ) − E'(τ) I_O(τ)``, with the
  running integrals ``I_E(τ) = ∫_0^τ E`` and ``I_O(τ) = ∫_0^τ O`` by composite Gauss–Legendre
  quadrature on panels shorter than a third of the local period 2π/|τ|.

Initial data (ψ(τ0), ψ'(τ0)) give a and b from the Wronskian. The error estimate of a value
adds the quadrature's (the difference of a 16- and a 10-point rule on every panel, a bound on
the 10-point rule's error and so on the 16-point one's) and the round-off of the combination
(a few ulp of its largest term). The closed form at high precision
(:class:`~asymptotics.CriticalSolution`) is the reference this is checked against.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import special

from truss.validation import TAU_I_MAX, ParameterError, as_choice, as_finite, as_positive

from ._scaling import CriticalEquation
from ._solution import CONVENTIONS, TAU_I_LIMIT, initial_data

__all__ = ["FLOAT64_FLOOR", "Float64Solution", "FundamentalSystem", "fundamental_system"]

#: The relative accuracy the float64 solution is trusted to: the engine uses it where the
#: target is at least this (measured against the closed form at 40 digits in the tests).
FLOAT64_FLOOR = 1e-10

_K_E = math.gamma(0.75) / math.sqrt(2.0)
_K_O = math.gamma(1.25) * math.sqrt(2.0)
#: Below this |τ| the power series of E and O are used (12 terms: exact to round-off).
_SERIES_TAU = 0.5
_NODES, _NODES_CHECK = 16, 10
_EPS = np.finfo(float).eps
#: Bound on the absolute error of E and O from SciPy's Bessel functions (and of E', O' over
#: max(1, |τ|)): measured at most 100 ulp against the closed form at 40 digits on [0, 30.3].
HOMOGENEOUS_ERROR = 128 * _EPS


def _series(tau: np.ndarray):
    """E, E', O, O' from their power series (|τ| small)."""
    t4 = tau**4
    e, de, o, do = np.ones_like(tau), np.zeros_like(tau), tau.copy(), np.ones_like(tau)
    ek, ok = np.ones_like(tau), tau.copy()
    for k in range(1, 12):
        ek = -ek * t4 / ((4 * k) * (4 * k - 1))
        ok = -ok * t4 / ((4 * k + 1) * (4 * k))
        e += ek
        o += ok
        with np.errstate(divide="ignore", invalid="ignore"):
            de += np.where(tau != 0, 4 * k * ek / tau, 0.0)
            do += np.where(tau != 0, (4 * k + 1) * ok / tau, 0.0)
    return e, de, o, do


def homogeneous(tau, derivatives: bool = True):
    """``(E, E', O, O')`` at τ (float64 arrays of the shape of ``tau``); without
    ``derivatives``, ``(E, O)``."""
    tau = np.asarray(tau, dtype=float)
    a = np.abs(tau)
    small = a < _SERIES_TAU
    x = 0.5 * a * a
    sign = np.where(tau < 0, -1.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.sqrt(a)
        jm, jp = special.jv(-0.25, x), special.jv(0.25, x)
        e, o = _K_E * r * jm, _K_O * r * jp
        if derivatives:  # d/d|τ| [√|τ| J_ν(τ²/2)] = J_ν/(2√|τ|) + |τ|^{3/2} J_ν'(τ²/2)
            de = _K_E * (jm / (2 * r) + a * r * (special.jv(-1.25, x) + 0.25 * jm / x))
            do = _K_O * (jp / (2 * r) + a * r * (special.jv(-0.75, x) - 0.25 * jp / x))
    es, des, os_, dos = _series(np.where(small, a, 0.0))
    e, o = np.where(small, es, e), sign * np.where(small, os_, o)
    if not derivatives:
        return e, o
    de, do = np.where(small, des, de), np.where(small, dos, do)
    return e, sign * de, o, do


@functools.lru_cache(maxsize=8)
def fundamental_system(tau_max: float) -> FundamentalSystem:
    """The fundamental system on [−``tau_max``, ``tau_max``] (cached per ``tau_max``)."""
    return FundamentalSystem(float(tau_max))


class FundamentalSystem:
    """E, O and P on a grid of nodes 0 = τ_0 < τ_1 < ... ≤ τ_max, and between them.

    At the nodes, E and O come from the Bessel functions and P from the running integrals
    (composite Gauss–Legendre: a 16-point rule on each panel between nodes, its error bounded
    by the difference with a 10-point rule). Between nodes each function is its Taylor series
    about the nearest node, with the coefficients of the equation's own recursion
    (y'' = f − τ²y), to :data:`_TAYLOR_TERMS` terms; the panels are shorter than a third of
    the local period 2π/τ_max, so the series converges like (π/3)^n/n!.
    """

    def __init__(self, tau_max: float):
        self.tau_max = tau_max
        n_panels = max(8, math.ceil(tau_max * max(tau_max, 1.0) * 3 / (2 * math.pi)))
        self.h = tau_max / n_panels
        self.nodes = np.linspace(0.0, tau_max, n_panels + 1)
        ie, io, err = self._panels(self.nodes[:-1], self.nodes[1:])
        ie = np.concatenate([[0.0], np.cumsum(ie)])
        io = np.concatenate([[0.0], np.cumsum(io)])
        e, de, o, do = homogeneous(self.nodes)
        # y and y' of (E, O, P) at the nodes, P = O I_E − E I_O and P' = O' I_E − E' I_O
        self.values = np.stack([e, o, o * ie - e * io])
        self.slopes = np.stack([de, do, do * ie - de * io])
        cum = np.concatenate([[0.0], np.cumsum(err)])
        # quadrature, the Bessel values' own error (HOMOGENEOUS_ERROR) and the products' round-off
        self.p_error = (
            (np.abs(o) + np.abs(e) + np.abs(do) + np.abs(de)) * cum
            + HOMOGENEOUS_ERROR * (np.abs(ie) + np.abs(io)) * np.maximum(1.0, self.nodes)
            + 8 * _EPS * (np.abs(o * ie) + np.abs(e * io) + np.abs(do * ie) + np.abs(de * io))
        )
        self.coef = self._taylor()
        self.dcoef = self.coef[..., 1:] * np.arange(1, _TAYLOR_TERMS)

    @staticmethod
    def _rule(lo, hi, n):
        x, w = np.polynomial.legendre.leggauss(n)
        mid, half = 0.5 * (hi + lo), 0.5 * (hi - lo)
        e, o = homogeneous(mid[..., None] + half[..., None] * x, derivatives=False)
        return half * (e @ w), half * (o @ w), half * ((np.abs(e) + np.abs(o)) @ w)

    def _panels(self, lo, hi):
        """(∫E, ∫O, error bound) on each panel [lo, hi]."""
        ie, io, mag = self._rule(lo, hi, _NODES)
        ce, co, _ = self._rule(lo, hi, _NODES_CHECK)
        return ie, io, np.abs(ie - ce) + np.abs(io - co) + 4 * _EPS * mag

    def _taylor(self) -> np.ndarray:
        """Taylor coefficients about every node, shape (nodes, 3, terms): c_{n+2} (n+2)(n+1)
        = f δ_n0 − (τ²y)_n, with f = 0 for E and O and 1 for P."""
        t0 = self.nodes[:, None]
        forcing = np.array([0.0, 0.0, 1.0])[None, :]
        c = [self.values.T, self.slopes.T]
        for n in range(_TAYLOR_TERMS - 2):
            tau2y = t0 * t0 * c[n]
            if n >= 1:
                tau2y = tau2y + 2 * t0 * c[n - 1]
            if n >= 2:
                tau2y = tau2y + c[n - 2]
            c.append(((forcing if n == 0 else 0.0) - tau2y) / ((n + 2) * (n + 1)))
        return np.stack(c, axis=-1)

    def at(self, tau):
        """``(E, E', O, O', P, P', error)`` at τ; ``error`` bounds the absolute error of P and
        P' (that of E, O is a few ulp of their size)."""
        tau = np.asarray(tau, dtype=float)
        a = np.abs(tau)
        if np.any(a > self.tau_max * (1 + 1e-12)):
            raise ParameterError(f"|tau| must be <= {self.tau_max:g} for this fundamental system")
        k = np.minimum(np.rint(a / self.h).astype(int), len(self.nodes) - 1)
        d = (a - self.nodes[k])[..., None]
        coef, dcoef = self.coef[k], self.dcoef[k]  # (..., 3, terms)
        y = coef[..., -1]
        for j in range(_TAYLOR_TERMS - 2, -1, -1):  # Horner
            y = y * d + coef[..., j]
        dy = dcoef[..., -1]
        for j in range(_TAYLOR_TERMS - 3, -1, -1):
            dy = dy * d + dcoef[..., j]
        sign = np.where(tau < 0, -1.0, 1.0)
        e, o, p = y[..., 0], y[..., 1], y[..., 2]
        de, do, dp = dy[..., 0], dy[..., 1], dy[..., 2]
        err = self.p_error[k] + 8 * _EPS * (np.abs(p) + np.abs(dp))
        return e, sign * de, sign * o, do, p, sign * dp, err


#: Terms of the Taylor series between nodes.
_TAYLOR_TERMS = 26


def basis(tau, tau_max: float):
    """``(E, E', O, O', P, P', error)`` at τ; ``error`` bounds the absolute error of P, P'."""
    return fundamental_system(tau_max).at(tau)


class Float64Solution:
    """ψ̃ = φ_δα̂ + γ φ_osc of the critical equation in float64 (fundamental system).

    The float64 counterpart of :class:`~asymptotics.CriticalSolution`, with the same
    ``c``, ``tau_i``, ``convention``, ``tau0``, ``y0``, ``dy0`` and :meth:`value`; values are
    floats with an error estimate (:meth:`value_error`), trusted to
    :data:`FLOAT64_FLOOR` relative.

    Parameters
    ----------
    c : float or CriticalEquation
        Forcing of the critical equation.
    tau_i : float
        Start time: the solution starts at τ = −τ_i (dimensionless, 0 < τ_i ≤ τ_i limit).
    convention : {"consistent", "printed", "slow"}
        Initial data of φ_δα̂ (see :mod:`asymptotics._solution`).
    tau_max : float, optional
        The largest |τ| evaluated (default: the largest start time of a phase scan, or τ_i).
    initial : (float, float), optional
        Explicit data (φ_δα̂(−τ_i), φ_δα̂'(−τ_i)); overrides ``convention`` (then "custom").
    """

    digits = None  # float64: no decimal-digit setting

    def __init__(self, c, tau_i, *, convention="consistent", tau_max=None, initial=None):
        self.c = c.c if isinstance(c, CriticalEquation) else as_positive("c", c)
        self.tau_i = as_positive("tau_i", tau_i)
        if self.tau_i > TAU_I_LIMIT:
            raise ParameterError(
                f"tau_i must be a finite number in (0, {TAU_I_MAX:g}] (got {tau_i!r})"
            )
        self.tau_max = max(self.tau_i, TAU_I_LIMIT if tau_max is None else float(tau_max))
        if initial is None:
            self.convention = as_choice("convention", convention, CONVENTIONS)
            t0, y0, dy0 = initial_data(self.c, self.tau_i, self.convention)
        else:
            if len(initial) != 2:
                raise ParameterError(f"initial must be a pair (value, slope) (got {initial!r})")
            self.convention = "custom"
            t0 = -self.tau_i
            y0, dy0 = (as_finite(f"initial[{k}]", v) for k, v in enumerate(initial))
        self.tau0, self.y0, self.dy0 = float(t0), float(y0), float(dy0)
        self._da, self._da_error = self._coefficients(self.y0, self.dy0, self.c)
        self._osc, self._osc_error = self._coefficients(1.0, 0.0, 0.0)

    def _coefficients(self, y0: float, dy0: float, c: float):
        """(c, a, b) of c P + a E + b O with the data (y0, dy0) at τ0 (W{E, O} = 1), and the
        error bound of (a, b) from the basis values at τ0."""
        e, de, o, do, p, dp, perr = (
            float(v[0]) for v in basis(np.array([self.tau0]), self.tau_max)
        )
        r0, r1 = y0 - c * p, dy0 - c * dp
        a, b = r0 * do - r1 * o, r1 * e - r0 * de
        m0 = max(1.0, abs(self.tau0))
        dr = abs(c) * perr + 4 * _EPS * (abs(y0) + abs(dy0) + abs(c * p) + abs(c * dp))
        da = HOMOGENEOUS_ERROR * (abs(r0) * m0 + abs(r1)) + (abs(do) + abs(o)) * dr
        db = HOMOGENEOUS_ERROR * (abs(r1) + abs(r0) * m0) + (abs(e) + abs(de)) * dr
        return (c, a, b), da + db + 4 * _EPS * (abs(a) + abs(b))

    def _coef(self, which: str, gamma: float):
        if which == "phi_osc":
            return self._osc
        if which == "phi_da":
            return self._da
        return tuple(a + gamma * b for a, b in zip(self._da, self._osc, strict=True))

    def evaluate(self, taus, which: str = "psi", *, gamma=0.0, derivative=False):
        """``which`` (φ_δα̂, φ_osc or ψ̃) or its τ-derivative on ``taus`` (float64 array)."""
        return self.evaluate_with_error(taus, which, gamma=gamma, derivative=derivative)[0]

    def evaluate_with_error(self, taus, which: str = "psi", *, gamma=0.0, derivative=False):
        """(values, absolute error estimates) of :meth:`evaluate`."""
        which = as_choice("which", which, ("phi_da", "phi_osc", "psi"))
        gamma = as_finite("gamma", gamma)
        taus = np.asarray(taus, dtype=float)
        w, a, b = self._coef(which, gamma)
        fit = {"phi_da": self._da_error, "phi_osc": self._osc_error}.get(
            which, self._da_error + abs(gamma) * self._osc_error
        )
        e, de, o, do, p, dp, bound = basis(taus, self.tau_max)
        if derivative:
            v = w * dp + a * de + b * do
            terms = np.abs(w * dp) + np.abs(a * de) + np.abs(b * do)
            homog, scale = np.maximum(1.0, np.abs(taus)), np.abs(de) + np.abs(do)
        else:
            v = w * p + a * e + b * o
            terms = np.abs(w * p) + np.abs(a * e) + np.abs(b * o)
            homog, scale = 1.0, np.abs(e) + np.abs(o)
        # P's bound, the basis values' own error, the coefficients' error, the round-off
        err = (
            abs(w) * bound
            + HOMOGENEOUS_ERROR * (abs(a) + abs(b)) * homog
            + fit * scale
            + 8 * _EPS * terms
        )
        return v, err

    def evaluate_pair(self, taus, which: str = "psi", *, gamma=0.0):
        """``which`` and its τ-derivative on ``taus`` from one evaluation of the basis."""
        w, a, b = self._coef(which, gamma)
        e, de, o, do, p, dp, _ = basis(np.asarray(taus, dtype=float), self.tau_max)
        return w * p + a * e + b * o, w * dp + a * de + b * do

    def value(self, which: str, tau, *, gamma=0.0, derivative: bool = False) -> float:
        """``which`` or its derivative at one τ (a float)."""
        return float(
            self.evaluate(np.array([float(tau)]), which, gamma=gamma, derivative=derivative)[0]
        )

    def value_error(self, which: str, tau, *, gamma=0.0) -> float:
        """The absolute error estimate of :meth:`value` at τ."""
        return float(self.evaluate_with_error(np.array([float(tau)]), which, gamma=gamma)[1][0])

    def __repr__(self) -> str:
        return (
            f"Float64Solution(c={self.c!r}, tau_i={self.tau_i!r}, convention={self.convention!r})"
        )
