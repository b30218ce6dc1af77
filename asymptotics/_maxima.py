"""Temporal maxima of φ_δα̂, φ_osc and ψ̃, their τ_i dependence and the phase-optimal maximum.

Candidates are located on the whole window with a float64 DOP853 solution (cheap, dense), then
every candidate within a margin of the best is refined on the closed form: a root of ψ'(τ) = 0
bracketed by the sign change, found at the solution's precision (never the largest grid value).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mpmath as mp
import numpy as np
from scipy.optimize import minimize_scalar

from truss.validation import as_finite, as_positive

from . import _basis
from ._ode import solve_dop853
from ._solution import CriticalSolution

__all__ = ["Extremum", "temporal_max", "phase_optimal_max", "envelope"]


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
    wd, wo = _weights(which, gamma)
    y0 = wd * float(sol.y0) + wo * 1.0
    dy0 = wd * float(sol.dy0)
    res = solve_dop853(wd * sol.c, t0, y0, dy0, tau_end, rtol=1e-11, atol=1e-13)
    # Grid finer than a tenth of the local half period π/|τ|.
    n = int(max(200, 20 * (abs(t0) ** 2 + tau_end**2) / math.pi + 20 * (tau_end - t0)))
    grid = np.linspace(t0, tau_end, n)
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
):
    """Maximise max_τ ψ̃ over the start time τ_i ∈ [tau_i_lo, tau_i_hi] (the phase).

    By default the interval is one period of the phase τ_i²/2 of the free oscillation:
    tau_i_hi = sqrt(tau_i_lo² + 4π). A scan with DOP853 is refined by a bounded scalar search on
    the closed form. Returns (tau_i, Extremum).
    """
    lo = as_positive("tau_i", tau_i_lo)
    hi = math.sqrt(lo * lo + 4 * math.pi) if tau_i_hi is None else as_positive("tau_i_hi", tau_i_hi)
    gamma = as_finite("gamma", gamma)

    def m_ode(ti):
        s = CriticalSolution(c, ti, convention=convention, digits=15, basis="real")
        res = solve_dop853(s.c, float(s.tau0), float(s.y0) + gamma, float(s.dy0), tau_end)
        grid = np.linspace(float(s.tau0), tau_end, 4000)
        return res.sol(grid)[0].max()

    tis = np.linspace(lo, hi, nscan)
    ms = np.array([m_ode(t) for t in tis])
    k = int(np.argmax(ms))
    a, b = tis[max(k - 1, 0)], tis[min(k + 1, nscan - 1)]

    def neg(ti):
        s = CriticalSolution(c, ti, convention=convention, digits=digits, basis=basis)
        return -temporal_max(s, "psi", gamma=gamma, tau_end=tau_end, errors=False).value

    opt = minimize_scalar(neg, bounds=(a, b), method="bounded", options={"xatol": 1e-9})
    ti = float(opt.x)
    s = CriticalSolution(c, ti, convention=convention, digits=digits, basis=basis)
    return ti, temporal_max(s, "psi", gamma=gamma, tau_end=tau_end)


def envelope(sol: CriticalSolution, taus):
    """Envelopes of |φ_osc| from the modulus of the incoming/outgoing basis function.

    φ_osc is real, so φ_osc = 2 Re(C₊ u1) = 2 Re(C₋ u2) exactly, with C₊ = W{φ, ū1}/W{u1, ū1}
    (likewise C₋). Hence |φ_osc| ≤ E₊ = 2|C₊||u1(τ)| and |φ_osc| ≤ E₋ = 2|C₋||u2(τ)| for every
    τ. For τ ≫ 1, u1 ~ ((1+i)τ)^{−1/2} e^{−iτ²/2} is a pure outgoing wave and E₊ touches |φ_osc|
    at the crests (the envelope); for τ ≪ −1 the same holds for E₋. Near the turning point τ = 0
    both are only bounds. Returns (E₋, E₊) as float64 arrays on ``taus``.
    """
    taus = np.asarray(taus, dtype=float)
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
