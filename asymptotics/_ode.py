"""Numerical solutions of the critical equation ψ'' = c − τ²ψ (independent of the closed forms).

``solve_mpmath`` uses mpmath's Taylor-series integrator ``odefun`` at a chosen precision;
``solve_dop853`` uses SciPy's DOP853 in float64 with dense output. Both integrate forward from
τ0 with data (ψ(τ0), ψ'(τ0)).
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["rhs", "solve_mpmath", "solve_dop853"]


def rhs(tau, y, c):
    """Right-hand side of y = (ψ, ψ'): (ψ', c − τ²ψ) (SciPy convention f(t, y, *args))."""
    return np.array([y[1], c - tau * tau * y[0]])


def solve_mpmath(c, tau0, y0, dy0, *, dps: int = 30):
    """Return τ ↦ (ψ(τ), ψ'(τ)) for τ ≥ τ0 from mpmath ``odefun`` at ``dps`` digits.

    The returned callable evaluates at the precision it was created with (mpmath caches the
    Taylor expansions; repeated calls at increasing τ are cheap).
    """
    with mp.workdps(dps):
        c = mp.mpf(c)
        f = mp.odefun(
            lambda t, y: [y[1], c - t * t * y[0]], mp.mpf(tau0), [mp.mpf(y0), mp.mpf(dy0)]
        )

    def solution(tau):
        with mp.workdps(dps):
            v = f(mp.mpf(tau))
            return v[0], v[1]

    return solution


def solve_dop853(c, tau0, y0, dy0, tau_end, *, rtol: float = 1e-12, atol: float = 1e-14):
    """SciPy DOP853 from τ0 to ``tau_end``; returns the ``OdeResult`` with dense output."""
    res = solve_ivp(
        rhs,
        (float(tau0), float(tau_end)),
        [float(y0), float(dy0)],
        method="DOP853",
        args=(float(c),),
        rtol=rtol,
        atol=atol,
        dense_output=True,
    )
    if not res.success:
        raise ArithmeticError(f"DOP853 failed: {res.message}")
    return res
