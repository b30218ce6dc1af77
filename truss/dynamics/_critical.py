"""The critical unloading rate of the perfect truss and the local constants κ and c.

On the symmetric trajectory (δα̂ = 0, ψ_A ≡ 0) of an unloading experiment, the antisymmetric
stiffness is ``f(t) = f(ψ_S(t); μ(t)) = b1 - b2 μ(t) + b3 ψ_S(t)²`` (the paper's eq. fDefn). The
critical rate ``r_c`` is the rate at which ``min_t f`` over the trajectory up to the snap just
touches zero: for ``r > r_c`` the trajectory lags enough that ``f > 0`` throughout, for
``r < r_c`` ``f`` becomes negative for a while (exponential growth of ψ_A). ``min f`` is located
on the dense output at a root of ``df/dt̂ = -b2 μ̇ + 2 b3 ψ_S ψ̇_S``; ``r_c`` is a root of
``r ↦ min f`` found by Brent's method.

At ``r_c`` the minimum is at ``t*`` with ``f(t*) = f'(t*) = 0`` and
``κ = f''(t*)``, computed analytically along the trajectory:
``d²f/dt̂² = -b2 μ̈ + 2 b3 (ψ̇_S² + ψ_S ψ̈_S)`` with ψ̈_S from the generated right-hand side. In
the paper's time ``t̃ = t̂/t_osc``, ``κ̃ = t_osc² κ̂``, and ``c = a0 t_osc / sqrt(κ̃)``
(paper's eq. CriticalEqn; ``= a0 / sqrt(κ̂)``, so c does not depend on t_osc).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..validation import ParameterError, as_choice, as_in_range
from ._experiment import Experiment, as_experiment
from ._protocols import mu_of_t, mudot_of_t
from ._reference import Trajectory, integrate

__all__ = ["CRITICAL_DEFAULTS", "CriticalRate", "critical_rate", "min_f"]


@dataclass(frozen=True)
class CriticalRate:
    """The critical rate and the local constants of the critical trajectory.

    Attributes
    ----------
    rate : float
        ``|μ̇|_c`` per ``time_unit``.
    rate_natural : float
        ``|dμ/dt̂|_c`` per natural time.
    kappa : float
        ``f''(t*)`` in ``time_unit`` (per t_osc² or per natural time²).
    kappa_natural, kappa_t_osc : float
        ``f''(t*)`` per natural time² and per t_osc².
    c : float
        ``a0 t_osc / sqrt(κ̃)`` (dimensionless; κ̃ in t_osc units).
    t_star : float
        Time of the touching minimum (``time_unit``), from the start of the protocol.
    mu_at_t_star, psi_s_at_t_star : float
        μ and ψ_S at ``t*``.
    a0, t_osc, mu0 : float
    protocol, time_unit, model : str
    trajectory : Trajectory
        The critical trajectory (dense, natural time).
    min_f_bracket : tuple
        ``(min f)`` at the two ends of the final bracket (their signs differ).
    experiment : Experiment
        The perfect experiment (δα̂ = ψ_A⁰ = 0, window ``"to-snap"``) at the critical rate, in
        the requested ``time_unit``, with the tolerances used.
    """

    rate: float
    rate_natural: float
    kappa: float
    kappa_natural: float
    kappa_t_osc: float
    c: float
    t_star: float
    mu_at_t_star: float
    psi_s_at_t_star: float
    a0: float
    t_osc: float
    mu0: float
    protocol: str
    time_unit: str
    model: str
    trajectory: Trajectory
    min_f_bracket: tuple
    experiment: Experiment

    def summary(self) -> dict:
        """JSON-able scalars."""
        keys = (
            "rate",
            "rate_natural",
            "kappa",
            "kappa_natural",
            "kappa_t_osc",
            "c",
            "t_star",
            "mu_at_t_star",
            "psi_s_at_t_star",
            "a0",
            "t_osc",
            "mu0",
            "protocol",
            "time_unit",
            "model",
        )
        out = {k: getattr(self, k) for k in keys}
        return {"rate_c": out.pop("rate"), **out}


def _f_parts(traj: Trajectory, t, coef):
    z = traj.reduced(t)
    e = traj.exp
    mu = mu_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural)
    mud = mudot_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural)
    f = coef["b1"] - coef["b2"] * mu + coef["b3"] * z[0] ** 2
    fd = -coef["b2"] * mud + 2 * coef["b3"] * z[0] * z[2]
    return f, fd, z, mu


def _f_second(traj: Trajectory, t, coef):
    """Analytic d²f/dt̂² at natural time ``t`` (scalar)."""
    e = traj.exp
    mu = float(mu_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural))
    y = traj(t)
    acc = e.module.rhs(t, y, *e.params(mu))
    # μ̈: zero for constant-rate protocols, -r s'(u)/T during a ramp
    mudd = 0.0
    if e.protocol == "ramp" and t < e.t_ramp_natural:
        u = t / e.t_ramp_natural
        mudd = -e.rate_natural * 6 * u * (1 - u) / e.t_ramp_natural
    return float(-coef["b2"] * mudd + 2 * coef["b3"] * (y[2] ** 2 + y[0] * acc[2]))


def min_f(exp: Experiment):
    """``(min f, t_min, trajectory)`` over the trajectory of ``exp`` up to the snap.

    ``f = b1 - b2 μ + b3 ψ_S²`` is the antisymmetric stiffness of the paper's eq. (fDefn); the
    minimum is located on the dense output (a root of ``df/dt̂``); ``t_min`` is in natural time.
    The experiment's integrator and tolerances are used.
    """
    traj = integrate(exp, stop_at_snap=True)
    coef = exp.coefficients
    t_end = traj.t_snap
    grid = []
    ts = traj.ts[traj.ts <= t_end]
    for a, b in zip(ts[:-1], ts[1:], strict=True):
        grid.extend(np.linspace(a, b, 5)[:-1])
    grid = np.append(np.asarray(grid), t_end)
    f, fd, _, _ = _f_parts(traj, grid, coef)
    i_best = int(np.argmin(f))
    best_f, best_t = float(f[i_best]), float(grid[i_best])
    for i in np.nonzero((fd[:-1] < 0) & (fd[1:] >= 0))[0]:
        tr = brentq(
            lambda t: float(_f_parts(traj, t, coef)[1]),
            grid[i],
            grid[i + 1],
            xtol=1e-14 * max(1.0, grid[i + 1]),
            rtol=4 * np.finfo(float).eps,
            maxiter=200,
        )
        fv = float(_f_parts(traj, tr, coef)[0])
        if fv < best_f:
            best_f, best_t = fv, tr
    return best_f, best_t, traj


#: Defaults of :func:`critical_rate` where they differ from :class:`Experiment`'s.
CRITICAL_DEFAULTS = {"protocol": "slow-manifold", "rtol": 1e-12, "atol": 1e-14}


def critical_rate(experiment=None, /, *, bracket=None, xtol=1e-11, **kwargs) -> CriticalRate:
    """The critical unloading rate ``|μ̇|_c`` of the perfect truss, κ and c.

    Parameters
    ----------
    experiment : Experiment, optional
        The experiment whose rate is sought: its truss (``model`` "linear" or "quartic", which
        agree on ψ_A ≡ 0; ``beta``, ``l0c``, ``t_osc``), start (``mu0``, ``protocol``,
        ``t_ramp``), ``time_unit`` and tolerances are used; its rate, imperfection, precursor
        and window are not (the critical rate is defined on the perfect, symmetric trajectory
        up to the snap). Default: built from ``kwargs``.
    bracket : (float, float), optional
        Rates (per ``time_unit``) bracketing the critical rate; found by scanning otherwise.
    xtol : float
        Absolute tolerance of the root in the rate (per natural time).
    **kwargs
        Fields of :class:`Experiment`; for a keyword call the defaults differ from the
        experiment's: ``protocol="slow-manifold"`` (no start-up oscillation to first order),
        ``rtol=1e-12``, ``atol=1e-14`` (r_c to better than 1e-9 relative). A sudden start from
        rest changes r_c by tens of percent with ``mu0`` (see docs/reproduction/dynamics.rst).

    Returns
    -------
    CriticalRate
    """
    exp = as_experiment(experiment, kwargs, CRITICAL_DEFAULTS)
    as_choice("model", exp.model, ("linear", "quartic"))
    as_in_range("rtol", exp.rtol, 0.0, 1e-6, lo_open=True)
    scale = exp.unit_scale
    perfect = exp.replace(
        rate=None,
        time_unit="natural",
        t_ramp=exp.t_ramp_natural,
        window="to-snap",
        dalpha=0.0,
        psi_a0=0.0,
        phase=0.0,
        method="reference",
        integrator="DOP853",
    )

    def m(r):
        return min_f(perfect.replace(rate=r))[0]

    lo, hi = _bracket(m, bracket, scale)
    mlo, mhi = m(lo), m(hi)
    if not (mlo < 0 < mhi):
        raise ParameterError(
            f"bracket does not contain the critical rate: min f = {mlo:.3g} at {lo * scale:g} and "
            f"{mhi:.3g} at {hi * scale:g} per {exp.time_unit} (need < 0 then > 0)"
        )
    rc = brentq(m, lo, hi, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=200)
    return _critical_result(exp, perfect.replace(rate=rc), (mlo, mhi))


def _bracket(m, bracket, scale):
    """The bracket in natural-time rates: the user's (sorted) or a scan."""
    if bracket is None:
        return _scan_bracket(m)
    lo, hi = sorted(float(b) / scale for b in bracket)
    if not lo > 0:
        raise ParameterError(f"bracket rates must be > 0 (got {bracket})")
    return lo, hi


def _critical_result(exp: Experiment, crit: Experiment, min_f_bracket) -> CriticalRate:
    """κ, c and the state at t* of the critical trajectory ``crit`` (natural time)."""
    scale = exp.unit_scale
    rc = crit.rate_natural
    _, t_star, traj = min_f(crit)
    coef = exp.coefficients
    kappa_nat = _f_second(traj, t_star, coef)
    if not kappa_nat > 0:
        raise RuntimeError(f"f'' at the critical minimum is not positive ({kappa_nat:g})")
    kappa_tosc = kappa_nat * exp.t_osc**2
    z = traj.reduced(t_star)
    return CriticalRate(
        rate=rc * scale,
        rate_natural=rc,
        kappa=kappa_tosc if exp.time_unit == "t_osc" else kappa_nat,
        kappa_natural=kappa_nat,
        kappa_t_osc=kappa_tosc,
        c=coef["a0"] * exp.t_osc / np.sqrt(kappa_tosc),
        t_star=t_star / scale,
        mu_at_t_star=float(traj.mu(t_star)),
        psi_s_at_t_star=float(z[0]),
        a0=coef["a0"],
        t_osc=exp.t_osc,
        mu0=exp.mu0,
        protocol=exp.protocol,
        time_unit=exp.time_unit,
        model=exp.model,
        trajectory=traj,
        min_f_bracket=min_f_bracket,
        experiment=exp.replace(rate=rc * scale, dalpha=0.0, psi_a0=0.0, window="to-snap"),
    )


def _scan_bracket(m, r0: float = 0.01, factor: float = 1.3, lo: float = 1e-5, hi: float = 10.0):
    """Natural-time rates ``a < b`` with ``m(a) < 0 < m(b)``, by geometric steps from ``r0``.

    ``min f`` is negative for slow unloading (the trajectory follows the equilibrium past μ_c)
    and positive for fast unloading (it lags behind); the scan walks from ``r0`` towards the
    sign change and returns the first bracket found.
    """
    r, v = r0, m(r0)
    while lo <= r <= hi:
        r2 = r * factor if v < 0 else r / factor
        v2 = m(r2)
        if (v < 0) != (v2 < 0):
            return (r, r2) if v < 0 else (r2, r)
        r, v = r2, v2
    raise RuntimeError(
        f"could not bracket the critical rate between {lo:g} and {hi:g} per natural time "
        f"(min f = {v:.3g} at {r:.3g}); pass bracket=(lo, hi)"
    )
