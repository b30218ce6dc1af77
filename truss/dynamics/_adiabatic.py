"""The adiabatic start: the state at μ0 of an unloading that began infinitely slowly long ago.

A constant-rate unloading ``μ(t̂) = μ0 − r t̂`` has a slow manifold ``q = Q(μ)``,
``q̇ = −r Q'(μ)``, with ``r² Q'' = a(Q, −r Q'; μ)`` (``a`` the model's accelerations). Its
expansion ``Q = Q0 + r² Q1 + r⁴ Q2 + …`` (``a(Q0, 0; μ) = 0``, the equilibrium) is asymptotic,
not convergent: its terms grow like ``(2k − 1)! (r/(ω L))^{2k}``, with ``ω`` the slowest
frequency and ``L`` the distance in μ to the fold of the branch. Near the fold (μ0 = 0.35,
``r ≈ 0.1`` per t_osc) the smallest term is ~1e-3, so no start *at* μ0 is free of oscillation
to better than that: the first-order start of the ``"slow-manifold"`` protocol leaves an
``O(r²)`` free oscillation which moves the critical rate by up to 5 %.

Far up the branch ``r/(ω L)`` is small (``ω ~ √μ``, ``L ~ μ``), and the second-order
slow-manifold data (positions to ``O(r⁴)``, velocities to ``O(r³)``, the derivatives in μ by
fourth-order central differences of equilibria) are free of oscillation to ``O((r/ωL)⁶)``.
Integrating from there down to μ0 (the compiled core, DOP853 at ``rtol = 1e-13``) carries the
trajectory adiabatically: the free oscillation excited on the way is exponentially small. The
start ``μ_s = μ0 + D`` is pushed up (``D = 0, 1/4, 1/2, 1, …, 32``) until the state at μ0 changes
by less than the target between two successive starts; that change is the reported estimate of
the free oscillation left (``free_oscillation``, in the norm ``max(|Δq|, |Δq̇|/ω)``).

This is the ``"adiabatic"`` protocol: its state at μ0, hence every result, does not depend on
where the unloading starts, only on μ(t̂) from μ0 on.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import codegen, statics
from ..validation import ParameterError
from ._core import integrate_segment

__all__ = ["AdiabaticStart", "adiabatic_start", "TARGET", "MAX_LIFT"]

#: Target of the free oscillation left by the start (``max(|Δq|, |Δq̇|/ω)``, dimensionless).
TARGET: float = 1e-12
#: Largest lift ``D = μ_s − μ0`` of the start above μ0.
MAX_LIFT: float = 32.0
#: Tolerances of the pre-integration from μ_s to μ0 (compiled DOP853).
PRE_RTOL, PRE_ATOL = 1e-13, 1e-15


@dataclass(frozen=True)
class AdiabaticStart:
    """The adiabatic state at μ0 and how it was obtained.

    Attributes
    ----------
    q, qdot : ndarray
        Positions and velocities (per natural time) at μ0, model coordinates.
    mu_start : float
        Where the pre-integration started (μ0 + lift).
    free_oscillation : float
        Change of the state at μ0 between the last two starts: the estimate of the free
        oscillation left, ``max(|Δq|∞, |Δq̇|∞/ω)``.
    converged : bool
        Whether ``free_oscillation`` reached :data:`TARGET` before :data:`MAX_LIFT`.
    previous : ndarray or None
        The state at μ0 ``(q, q̇)`` from the previous (lower) start: a result computed from it
        instead differs by the effect of the free oscillation left (an error estimate).
    """

    q: np.ndarray
    qdot: np.ndarray
    mu_start: float
    free_oscillation: float
    converged: bool
    previous: np.ndarray | None = None


def adiabatic_start(exp, rate_natural: float) -> AdiabaticStart:
    """The adiabatic state of ``exp`` at its μ0 for the rate ``r`` (per natural time)."""
    key = (exp.model, exp.mu0, exp.dalpha, exp.beta, exp.l0c, exp.alpha)
    return _adiabatic_cached(key, float(rate_natural))


@lru_cache(maxsize=4096)
def _adiabatic_cached(key, r: float) -> AdiabaticStart:
    model, mu0, dalpha, beta, l0c, alpha = key
    omega = _slowest_frequency(key)
    best, best_mu, change, previous = None, mu0, np.inf, None
    lifts = [0.0] + [0.25 * 2.0**k for k in range(int(np.log2(MAX_LIFT / 0.25)) + 1)]
    for lift in lifts:
        try:
            y = _state_at_mu0(key, mu0 + lift, r)
        except (RuntimeError, ParameterError, np.linalg.LinAlgError):
            if best is None:
                continue  # fast unloading close to the fold: the series fails; start higher
            break  # no equilibrium that far up (the branch ends): keep the last start
        if best is not None:
            n = y.size // 2
            d = y - best
            change = max(np.abs(d[:n]).max(), np.abs(d[n:]).max() / omega)
        best, best_mu, previous = y, mu0 + lift, best
        if change <= TARGET:
            break
    if best is None:
        raise RuntimeError(
            f"no adiabatic start for the rate {r:.6g} per natural time: the slow-manifold "
            f"series fails at every start up to mu0 + {MAX_LIFT:g}"
        )
    n = best.size // 2
    q, qdot = best[:n].copy(), best[n:].copy()
    for a in (q, qdot, previous):
        if a is not None:
            a.setflags(write=False)
    return AdiabaticStart(q, qdot, best_mu, float(change), bool(change <= TARGET), previous)


@lru_cache(maxsize=64)
def _slowest_frequency(key) -> float:
    model, mu0, dalpha, beta, l0c, alpha = key
    eq = statics.equilibrium(
        mu0, state="inverted", dalpha=dalpha, model=model, beta=beta, l0c=l0c, alpha=alpha
    )
    omegas = [m.omega for m in eq.modes if m.omega]
    if not omegas:
        raise ParameterError(f"the inverted state at mu0={mu0} is not stable")
    return float(min(omegas))


def _state_at_mu0(key, mu_s: float, r: float) -> np.ndarray:
    """Second-order slow-manifold data at ``mu_s``, integrated down to μ0."""
    model, mu0, dalpha, beta, l0c, alpha = key
    y_s = _slow_manifold(key, mu_s, r)
    if mu_s == mu0:
        return y_s
    p = codegen.param_vector(model, mu=mu_s, dalpha=dalpha, beta=beta, l0c=l0c, alpha=alpha)
    c = codegen.coefficient_values(beta, l0c)
    return integrate_segment(
        model,
        y_s,
        p,
        mu0=mu_s,
        rate_natural=r,
        t_end=(mu_s - mu0) / r,
        rtol=PRE_RTOL,
        atol=PRE_ATOL,
        fcoef=(c["b1"], c["b2"], c["b3"]),
    )


def _step(key, mu_s: float) -> float:
    """Difference step in μ: small against the distance to the loss of the inverted state."""
    model, mu0, dalpha, beta, l0c, alpha = key
    mu_loss, _ = statics.loss_of_inverted_state(codegen.coefficient_values(beta, l0c))
    return min(0.02, 0.05 * (mu_s - mu_loss))


@lru_cache(maxsize=256)
def _equilibria(key, mu_s: float) -> tuple:
    """Equilibria ``Q0`` on the stencil ``mu_s + j h``, ``j = −4 … 4`` (rate-independent)."""
    model, mu0, dalpha, beta, l0c, alpha = key
    h = _step(key, mu_s)
    eq = statics.equilibrium(
        mu_s, state="inverted", dalpha=dalpha, model=model, beta=beta, l0c=l0c, alpha=alpha
    )
    mod = codegen.load_model(model)
    qs = {0: np.asarray(eq.q, dtype=float)}
    for sign in (1, -1):
        q = qs[0]
        for j in range(1, 5):
            q = statics.newton_equilibrium(mod, q, _params(key, mu_s + sign * j * h))
            qs[sign * j] = q
    return h, tuple(qs[j] for j in range(-4, 5))


def _params(key, mu: float) -> tuple:
    model, mu0, dalpha, beta, l0c, alpha = key
    return codegen.param_vector(model, mu=mu, dalpha=dalpha, beta=beta, l0c=l0c, alpha=alpha)


def _d1(f, i: int, h: float):
    """Fourth-order central first derivative at index ``i`` of the list ``f``."""
    return (f[i - 2] - 8 * f[i - 1] + 8 * f[i + 1] - f[i + 2]) / (12 * h)


def _d2(f, i: int, h: float):
    """Fourth-order central second derivative at index ``i`` of the list ``f``."""
    return (-f[i - 2] + 16 * f[i - 1] - 30 * f[i] + 16 * f[i + 1] - f[i + 2]) / (12 * h * h)


def _slow_manifold(key, mu_s: float, r: float) -> np.ndarray:
    """``(Q, −r Q')`` at ``mu_s``: two fixed-point corrections ``a(Q, −r Q'; μ) = r² Q''`` of
    the equilibria, the derivatives by central differences on the stencil."""
    h, q0 = _equilibria(key, mu_s)
    mus = [mu_s + j * h for j in range(-4, 5)]
    # first correction on the inner stencil j = −2 … 2 (indices 2 … 6)
    q1 = [
        _solve(key, mus[i], q0[i], -r * _d1(q0, i, h), r * r * _d2(q0, i, h)) for i in range(2, 7)
    ]
    # second correction at μ_s (index 2 of q1)
    v = -r * _d1(q1, 2, h)
    q2 = _solve(key, mu_s, q1[2], v, r * r * _d2(q1, 2, h))
    return np.concatenate([q2, v])


def _solve(key, mu: float, q, v, target, *, tol: float = 1e-14, maxiter: int = 20):
    """Solve ``a(q, v; μ) = target`` for ``q`` by Newton's method (``v`` fixed)."""
    mod = codegen.load_model(key[0])
    p = _params(key, mu)
    n = len(q)
    q = np.array(q, dtype=float)
    for _ in range(maxiter):
        y = np.concatenate([q, v])
        res = np.asarray(mod.rhs(0.0, y, *p), dtype=float)[n:] - target
        J = np.asarray(mod.jac(0.0, y, *p), dtype=float)[n:, :n]
        dq = np.linalg.solve(J, -res)
        q += dq
        if np.abs(dq).max() <= tol * max(1.0, np.abs(q).max()):
            return q
    raise RuntimeError(f"the slow-manifold correction did not converge at mu={mu:g}")
