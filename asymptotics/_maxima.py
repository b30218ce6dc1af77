"""Temporal maxima of φ_δα̂, φ_osc and ψ̃, their τ_i dependence and the phase-optimal maximum.

On the closed form (:class:`CriticalSolution`), candidates are located on the whole window with
a float64 DOP853 solution (cheap, dense), then every candidate within a margin of the best is
refined on the closed form: a root of ψ'(τ) = 0 bracketed by the sign change, found at the
solution's precision (never the largest grid value). On the float64 solution
(:class:`Float64Solution`) the same candidates are located on its own values and refined by
Newton's method on its derivative; the errors are its own error estimates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mpmath as mp
import numpy as np
from scipy.optimize import minimize_scalar

from truss.validation import as_finite, as_positive

from . import _basis
from ._float64 import Float64Solution, homogeneous
from ._ode import solve_dop853
from ._solution import CriticalSolution

__all__ = [
    "SOLUTION_METHODS",
    "Extremum",
    "temporal_max",
    "phase_optimal_max",
    "envelope",
    "solution",
]

#: How the critical equation is solved: its closed form at a chosen precision (mpmath), or the
#: float64 fundamental system (:mod:`asymptotics._float64`), trusted to ``FLOAT64_FLOOR``.
SOLUTION_METHODS = ("closed-form", "float64")


def solution(c, tau_i, *, convention="consistent", digits=16, basis="real", method="closed-form"):
    """The solution from τ = −τ_i by ``method`` (:data:`SOLUTION_METHODS`): a
    :class:`CriticalSolution` at ``digits`` digits in ``basis``, or a :class:`Float64Solution`
    (``digits`` unused)."""
    if method == "float64":
        return Float64Solution(c, tau_i, convention=convention)
    return CriticalSolution(c, tau_i, convention=convention, digits=digits, basis=basis)


@dataclass(frozen=True)
class Extremum:
    """A temporal maximum: location τ (dimensionless) and value; ``interior`` is False if it is
    an end point of the window (no zero of the derivative).

    ``tau_error`` and ``value_error`` estimate the errors of both: the change when the root of
    the derivative is located again and the value evaluated again at ten more digits (plus the
    rounding of the value to a float); zero for ``tau`` at an end point.
    """

    tau: float
    value: float
    interior: bool
    tau_error: float = 0.0
    value_error: float = 0.0


def _weights(which, gamma):
    if which == "phi_osc":
        return 0.0, 1.0
    if which == "phi_da":
        return 1.0, 0.0
    return 1.0, float(gamma)


def temporal_max(
    sol: CriticalSolution, which="psi", *, gamma=0.0, tau_end=5.0, absolute=False, errors=True
):
    """Largest value of ``which`` (or of its modulus) on [−τ_i, tau_end].

    Parameters
    ----------
    sol : CriticalSolution
    which : {"psi", "phi_da", "phi_osc"}
    gamma : float
        γ = ψ_A⁰/δα̂ (only for ``"psi"``).
    tau_end : float
        End of the window (dimensionless τ, > −τ_i).
    absolute : bool
        Maximise |ψ| rather than ψ.
    errors : bool
        Estimate ``tau_error`` and ``value_error`` (a second location at ten more digits);
        False for inner loops (scans, the phase optimisation), where they stay 0.
    """
    gamma = as_finite("gamma", gamma)
    tau_end = as_finite("tau_end", tau_end)
    t0 = float(sol.tau0)
    if not tau_end > t0:
        raise ValueError(f"tau_end must be > -tau_i = {t0} (got {tau_end})")
    if isinstance(sol, Float64Solution):
        return _temporal_max_float64(sol, which, gamma, tau_end, absolute, errors)
    wd, wo = _weights(which, gamma)
    y0 = wd * float(sol.y0) + wo * 1.0
    dy0 = wd * float(sol.dy0)
    res = solve_dop853(wd * sol.c, t0, y0, dy0, tau_end, rtol=1e-11, atol=1e-13)
    grid = _grid(t0, tau_end)
    n = grid.size
    y, dy = res.sol(grid)
    f = np.abs(y) if absolute else y
    best = f.max()
    margin = 1e-3 * max(1.0, abs(best))
    cands = []
    g = np.sign(y) * dy if absolute else dy
    for k in range(n - 1):
        if g[k] > 0 >= g[k + 1] and max(f[k], f[k + 1]) > best - margin:
            cands.append((grid[k], grid[k + 1]))
    results = []
    for a, b in cands:
        r = _root_of_derivative(sol, which, gamma, a, b, sol.digits)
        v = sol.value(which, r, gamma=gamma)
        results.append((Extremum(float(r), float(abs(v) if absolute else v), True), (a, b)))
    for t in (t0, tau_end):
        v = sol.value(which, t, gamma=gamma)
        results.append((Extremum(float(t), float(abs(v) if absolute else v), False), None))
    best, bracket = max(results, key=lambda e: e[0].value)
    if not errors:
        return best
    return _with_errors(sol, which, gamma, best, bracket, absolute)


def _grid(t0: float, tau_end: float) -> np.ndarray:
    """A grid finer than a tenth of the local half period π/|τ| on [t0, tau_end]."""
    n = int(max(200, 20 * (abs(t0) ** 2 + tau_end**2) / math.pi + 20 * (tau_end - t0)))
    return np.linspace(t0, tau_end, n)


def _temporal_max_float64(sol, which, gamma, tau_end, absolute, errors) -> Extremum:
    """:func:`temporal_max` on the float64 solution: every candidate refined at once by
    Newton's method on ψ' = 0, with ψ'' = c_eff − τ²ψ from the equation itself (kept inside
    its grid bracket; quadratic convergence from a tenth of a half period: six steps reach
    round-off)."""
    grid = _grid(sol.tau0, tau_end)
    y, dy = sol.evaluate_pair(grid, which, gamma=gamma)
    f = np.abs(y) if absolute else y
    g = np.sign(y) * dy if absolute else dy
    best = f.max()
    margin = 1e-3 * max(1.0, abs(best))
    ks = np.nonzero((g[:-1] > 0) & (g[1:] <= 0) & (np.maximum(f[:-1], f[1:]) > best - margin))[0]
    ceff = 0.0 if which == "phi_osc" else sol.c
    lo, hi = grid[ks], grid[ks + 1]
    t = 0.5 * (lo + hi)
    for _ in range(6):
        v, d = sol.evaluate_pair(t, which, gamma=gamma)
        curv = ceff - t * t * v
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(curv != 0, d / curv, 0.0)
        t = np.clip(t - step, lo, hi)
    taus = np.concatenate([t, [grid[0], grid[-1]]])
    interior = np.concatenate([np.ones(t.size, bool), [False, False]])
    vals, errs = sol.evaluate_with_error(taus, which, gamma=gamma)
    score = np.abs(vals) if absolute else vals
    i = int(np.argmax(score))
    tau = float(taus[i])
    if not errors:
        return Extremum(tau, float(score[i]), bool(interior[i]))
    tau_error = 0.0
    if interior[i]:  # the derivative's error (and residual) over the curvature
        d, derr = sol.evaluate_with_error(taus[i : i + 1], which, gamma=gamma, derivative=True)
        curv = abs(ceff - tau * tau * float(vals[i]))
        resid = abs(float(d[0])) + float(derr[0])
        tau_error = 2e-15 * max(1.0, abs(tau)) + (resid / curv if curv > 0 else 0.0)
    rounding = abs(float(score[i])) * 2.0**-53
    return Extremum(tau, float(score[i]), bool(interior[i]), tau_error, float(errs[i]) + rounding)


def _root_of_derivative(sol, which, gamma, a, b, digits):
    """The zero of the τ-derivative of ``which`` in ``[a, b]``, at ``digits`` digits."""
    dps = sol.eval_dps(max(abs(a), abs(b))) + digits - sol.digits

    def df(t):
        return sol._value(which, t, gamma, True, dps)

    with mp.workdps(digits):
        return mp.findroot(df, (mp.mpf(a), mp.mpf(b)), solver="anderson")


def _with_errors(sol, which, gamma, best: Extremum, bracket, absolute) -> Extremum:
    """``best`` with its errors estimated by a second location and evaluation at ten more
    digits (see :class:`Extremum`)."""
    tau_hi = mp.mpf(best.tau)
    if bracket is not None:
        tau_hi = _root_of_derivative(sol, which, gamma, *bracket, sol.digits + 10)
    v_hi = sol._value(which, tau_hi, gamma, False, sol.eval_dps(best.tau) + 10)
    v_hi = float(abs(v_hi) if absolute else v_hi)
    rounding = abs(best.value) * 2.0**-53
    return Extremum(
        best.tau,
        best.value,
        best.interior,
        tau_error=float(abs(tau_hi - mp.mpf(best.tau))) if bracket is not None else 0.0,
        value_error=abs(v_hi - best.value) + rounding,
    )


def phase_optimal_max(
    c,
    gamma,
    tau_i_lo,
    tau_i_hi=None,
    *,
    convention="consistent",
    digits=20,
    tau_end=5.0,
    nscan=48,
    basis="d",
    method="closed-form",
):
    """Maximise max_τ ψ̃ over the start time τ_i ∈ [tau_i_lo, tau_i_hi] (the phase).

    By default the interval is one period of the phase τ_i²/2 of the free oscillation:
    tau_i_hi = sqrt(tau_i_lo² + 4π). A scan (float64) is refined by a bounded scalar search on
    the solution of ``method`` (:data:`SOLUTION_METHODS`: the closed form at ``digits`` in
    ``basis``, or the float64 solution). Returns (tau_i, Extremum).
    """
    lo = as_positive("tau_i", tau_i_lo)
    hi = math.sqrt(lo * lo + 4 * math.pi) if tau_i_hi is None else as_positive("tau_i_hi", tau_i_hi)
    gamma = as_finite("gamma", gamma)

    def make(ti):
        return solution(c, ti, convention=convention, digits=digits, basis=basis, method=method)

    def m_scan(ti):  # the largest value on a grid finer than a tenth of the half period
        s = Float64Solution(c, ti, convention=convention)
        return s.evaluate(_grid(s.tau0, tau_end), "psi", gamma=gamma).max()

    tis = np.linspace(lo, hi, nscan)
    ms = np.array([m_scan(t) for t in tis])
    k = int(np.argmax(ms))
    a, b = tis[max(k - 1, 0)], tis[min(k + 1, nscan - 1)]

    def neg(ti):
        return -temporal_max(make(ti), "psi", gamma=gamma, tau_end=tau_end, errors=False).value

    opt = minimize_scalar(neg, bounds=(a, b), method="bounded", options={"xatol": 1e-9})
    ti = float(opt.x)
    return ti, temporal_max(make(ti), "psi", gamma=gamma, tau_end=tau_end)


def envelope(sol: CriticalSolution, taus):
    """Envelopes of |φ_osc| from the modulus of the incoming/outgoing basis function.

    φ_osc is real, so φ_osc = 2 Re(C₊ u1) = 2 Re(C₋ u2) exactly, with C₊ = W{φ, ū1}/W{u1, ū1}
    (likewise C₋). Hence |φ_osc| ≤ E₊ = 2|C₊||u1(τ)| and |φ_osc| ≤ E₋ = 2|C₋||u2(τ)| for every
    τ. For τ ≫ 1, u1 ~ ((1+i)τ)^{−1/2} e^{−iτ²/2} is a pure outgoing wave and E₊ touches |φ_osc|
    at the crests (the envelope); for τ ≪ −1 the same holds for E₋. Near the turning point τ = 0
    both are only bounds. Returns (E₋, E₊) as float64 arrays on ``taus``.
    """
    taus = np.asarray(taus, dtype=float)
    if isinstance(sol, Float64Solution):
        return _envelope_float64(sol, taus)
    out_p = np.empty_like(taus)
    out_m = np.empty_like(taus)
    with mp.workdps(sol.coef_dps):
        t_ref = mp.mpf(0)
        phi = sol.phi_osc(t_ref)
        dphi = sol.phi_osc(t_ref, derivative=True)
        u1, u2, du1, du2 = _basis.d_basis(t_ref)
        cp = (phi * mp.conj(du1) - dphi * mp.conj(u1)) / (u1 * mp.conj(du1) - du1 * mp.conj(u1))
        cm = (phi * mp.conj(du2) - dphi * mp.conj(u2)) / (u2 * mp.conj(du2) - du2 * mp.conj(u2))
    for k, t in enumerate(taus.ravel()):
        with mp.workdps(sol.eval_dps(t)):
            u1, u2, _, _ = _basis.d_basis(t)
            out_p.ravel()[k] = float(2 * abs(cp) * abs(u1))
            out_m.ravel()[k] = float(2 * abs(cm) * abs(u2))
    return out_m, out_p


def _envelope_float64(sol: Float64Solution, taus: np.ndarray):
    """:func:`envelope` from the float64 basis: u1 = D0 E + (1+i) D0' O and
    u2 = D0 E + (−1+i) D0' O (:mod:`asymptotics._basis`)."""
    with mp.workdps(30):
        d0, d0p = (float(v) for v in _basis.d_at_zero())
    phi = sol.value("phi_osc", 0.0)
    dphi = sol.value("phi_osc", 0.0, derivative=True)
    # at τ = 0: E = 1, E' = 0, O = 0, O' = 1
    coef = []
    for k in (1 + 1j, -1 + 1j):
        u, du = d0, k * d0p
        cu, cdu = np.conj(u), np.conj(du)
        coef.append((phi * cdu - dphi * cu) / (u * cdu - du * cu))
    e, _, o, _ = homogeneous(taus)
    u1 = d0 * e + (1 + 1j) * d0p * o
    u2 = d0 * e + (-1 + 1j) * d0p * o
    return 2 * abs(coef[1]) * np.abs(u2), 2 * abs(coef[0]) * np.abs(u1)
