"""Closed forms of the shallow, inextensible clamped arch and of the clamped Euler beam.

Nondimensional: lengths in L, forces in B/L², time in L²√(ρA/B). With ξ = x/L − 1/2 and the
clamps at w'(∓1/2) = ±α (clamps pointing up), the symmetric equilibria of
``w'''' + τ² w'' = 0`` (``τ² = P L²/B``) are
``w/α = (cos τξ − cos(τ/2)) / (τ sin(τ/2))`` with the end-shortening
``μ(τ) = (1 − sin τ / τ) / (4 sin²(τ/2))`` (inextensibility, ``ΔL = ½∫w'²``) and the midpoint
height ``h/α = tan(τ/4)/τ``: natural branch τ ∈ (0, 2π) (h > 0), inverted branch
τ ∈ (2π, 4π) (h < 0). The antisymmetric mode bifurcates where ``tan(τ/2) = τ/2``, at which
μ = 1/4 exactly; the inverted branch folds at the minimum of μ(τ), μ* = 0.247050.
"""

from __future__ import annotations

from functools import cache

import mpmath as mp

#: Working precision (decimal digits) of the closed forms, independent of the ambient mp.dps.
DPS = 30

__all__ = [
    "shallow_mu",
    "shallow_fold",
    "shallow_bifurcation",
    "shallow_natural_tau",
    "shallow_natural_height",
    "shallow_natural_period",
    "clamped_beam_frequencies",
    "clamped_buckling_loads",
]


def shallow_mu(tau):
    """μ(τ) on the symmetric branches (see the module docstring)."""
    tau = mp.mpf(tau)
    return (1 - mp.sin(tau) / tau) / (4 * mp.sin(tau / 2) ** 2)


@cache
def shallow_fold() -> tuple[float, float]:
    """(τ*, μ*) of the fold of the inverted branch: dμ/dτ = 0 in (2π, 4π) (at :data:`DPS`
    digits, rounded to float)."""
    with mp.workdps(DPS):
        tau = mp.findroot(lambda t: mp.diff(shallow_mu, t), 9.2)
        return float(tau), float(shallow_mu(tau))


@cache
def shallow_bifurcation() -> tuple[float, float]:
    """(τ_c, μ_c): tan(τ/2) = τ/2 on the inverted branch; μ_c = 1/4 exactly (at :data:`DPS`
    digits, rounded to float)."""
    with mp.workdps(DPS):
        tau = 2 * mp.findroot(lambda u: mp.tan(u) - u, 4.49)
        return float(tau), float(shallow_mu(tau))


def shallow_natural_tau(mu: float) -> float:
    """τ on the natural branch (0, 2π) with μ(τ) = μ (μ > 1/6)."""
    return float(
        mp.findroot(
            lambda t: shallow_mu(t) - mu,
            (mp.mpf("0.1"), 2 * mp.pi - mp.mpf("1e-6")),
            solver="anderson",
        )
    )


def shallow_natural_height(mu: float) -> float:
    """h/(αL) of the natural state at μ."""
    t = mp.mpf(shallow_natural_tau(mu))
    return float(mp.tan(t / 4) / t)


def _antisym_det(om, tau):
    s = mp.sqrt(tau**4 + 4 * om**2)
    k1, k2 = mp.sqrt((tau**2 + s) / 2), mp.sqrt((s - tau**2) / 2)
    # v = A sin(k1 ξ) + C sinh(k2 ξ), v(1/2) = v'(1/2) = 0
    return mp.sin(k1 / 2) * k2 * mp.cosh(k2 / 2) - mp.sinh(k2 / 2) * k1 * mp.cos(k1 / 2)


def _sym_det(om, tau):
    # v = A cos(k1 ξ) + C cosh(k2 ξ) + D cos(τ ξ): the D term is driven by the tension
    # perturbation δP w0''; conditions v(1/2) = v'(1/2) = 0 and ∫ w0' v' dξ = 0 (inextensibility).
    s = mp.sqrt(tau**4 + 4 * om**2)
    k1, k2 = mp.sqrt((tau**2 + s) / 2), mp.sqrt((s - tau**2) / 2)
    h = mp.mpf(1) / 2

    def w0p(x):  # w0' up to a constant factor: -sin(τ x)
        return -mp.sin(tau * x)

    def col(f, fp):
        return [f(h), fp(h), 2 * mp.quad(lambda x: w0p(x) * fp(x), [0, h])]

    c1 = col(lambda x: mp.cos(k1 * x), lambda x: -k1 * mp.sin(k1 * x))
    c2 = col(lambda x: mp.cosh(k2 * x), lambda x: k2 * mp.sinh(k2 * x))
    c3 = col(lambda x: mp.cos(tau * x), lambda x: -tau * mp.sin(tau * x))
    return mp.det(mp.matrix([[c1[i], c2[i], c3[i]] for i in range(3)]))


def _first_root(f, lo, hi, n=400):
    xs = [lo + (hi - lo) * i / n for i in range(n + 1)]
    fs = [f(x) for x in xs]
    for a, b, fa, fb in zip(xs, xs[1:], fs, fs[1:], strict=False):
        if fa == 0:
            return a
        if fa * fb < 0:
            return mp.findroot(f, (a, b), solver="illinois")
    raise ValueError("no root in the bracket")


def shallow_natural_period(mu: float = 0.25) -> dict:
    """Lowest antisymmetric and symmetric (inextensible) frequencies of the natural state.

    Returns ``omega_antisymmetric``, ``omega_symmetric`` (rad per L²√(ρA/B)) and ``period``
    (the lowest, in units of L²√(ρA/B)): 0.10865 at μ = 1/4 (antisymmetric mode; the paper's
    t* = 0.108).
    """
    tau = mp.mpf(shallow_natural_tau(mu))
    wa = _first_root(lambda w: _antisym_det(w, tau), mp.mpf(5), mp.mpf(150))
    ws = _first_root(lambda w: _sym_det(w, tau), mp.mpf(5), mp.mpf(150), n=150)
    w = min(wa, ws)
    return {
        "omega_antisymmetric": float(wa),
        "omega_symmetric": float(ws),
        "period": float(2 * mp.pi / w),
        "tau": float(tau),
    }


def clamped_beam_frequencies(k: int = 3) -> list[float]:
    """(βL)² of the first ``k`` modes of the clamped-clamped Euler beam: cos β cosh β = 1."""
    out = []
    for j in range(1, k + 1):
        guess = (j + mp.mpf(1) / 2) * mp.pi
        b = mp.findroot(lambda x: mp.cos(x) * mp.cosh(x) - 1, guess)
        out.append(float(b**2))
    return out


def clamped_buckling_loads() -> tuple[float, float]:
    """(symmetric, antisymmetric) buckling loads of the clamped column, P L²/B:
    4π² and τ² with tan(τ/2) = τ/2 (80.763)."""
    tau = 2 * mp.findroot(lambda u: mp.tan(u) - u, 4.49)
    return float(4 * mp.pi**2), float(tau**2)
