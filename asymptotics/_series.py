"""Large-|τ| expansion of the slow solution of ψ'' + τ²ψ = c (no free oscillation).

Substituting ψ = Σ_k c_k τ^{-2-4k} in τ²ψ = c - ψ'' gives c_0 = c and the recurrence
``c_{k+1} = -(4k+2)(4k+3) c_k``, i.e.

    ψ ~ c/τ² - 6c/τ⁶ + 252c/τ¹⁰ - 27720c/τ¹⁴ + ...   (|τ| → ∞, either sign of τ).

The series diverges (|c_k| grows like (4k)!/(4^{2k}...)); the terms decrease while
(4k+2)(4k+3) < τ⁴, so the optimal truncation is near k ≈ τ²/4 with an error of order of the first
omitted term, roughly exp(-τ²/2).
"""

from __future__ import annotations

import mpmath as mp

__all__ = ["slow_series_coefficients", "slow_series"]


def slow_series_coefficients(n: int, c=1):
    """The first ``n`` coefficients c_k of ψ ~ Σ c_k τ^{-2-4k} (exact integers times c)."""
    out = []
    ck = c
    for k in range(int(n)):
        out.append(ck)
        ck = -(4 * k + 2) * (4 * k + 3) * ck
    return out


def slow_series(tau, c=1, *, nterms: int | None = None):
    """Optimally truncated expansion of the slow solution and of its derivative at τ.

    Parameters
    ----------
    tau : mpmath number or float
        Dimensionless time of the critical equation, |τ| ≥ 2 (the series is useless below).
    c : number
        Forcing of the critical equation.
    nterms : int, optional
        Number of terms; by default the terms are summed while they decrease in magnitude.

    Returns
    -------
    value, derivative, error_estimate
        The error estimate is the magnitude of the first omitted term of the value series.
    """
    tau = mp.mpf(tau)
    if abs(tau) < 2:
        raise ValueError(f"slow_series needs |tau| >= 2 (got {mp.nstr(tau, 6)})")
    c = mp.mpf(c)
    val = mp.mpf(0)
    der = mp.mpf(0)
    ck = c
    k = 0
    inv4 = 1 / tau**4
    term = c / tau**2
    while True:
        val += term
        der += -(4 * k + 2) * term / tau
        nxt = -(4 * k + 2) * (4 * k + 3) * term * inv4
        k += 1
        ck = nxt
        if nterms is not None:
            if k >= nterms:
                return val, der, abs(nxt)
        elif abs(nxt) >= abs(term):
            return val, der, abs(nxt)
        term = ck
