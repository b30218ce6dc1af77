"""Public simulation API: :func:`simulate`, :func:`initial_state`, :func:`phase_envelope`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import ParameterError, as_choice, as_in_range, as_int_in_range
from . import _setup
from ._protocols import t_stop, window_end
from ._reference import INTEGRATORS, Trajectory, integrate, max_abs_on

__all__ = ["SimulationResult", "simulate", "initial_state", "phase_envelope", "PhaseEnvelope"]

METHODS = ("reference", "fast")


@dataclass(frozen=True)
class SimulationResult:
    """Outcome of one unloading experiment.

    Times are in ``time_unit`` (``"t_osc"``: the paper's ``t̃ = t̂/t_osc``; ``"natural"``: ``t̂``);
    the ``*_natural`` fields are in natural time. Velocities in ``y``/``psi`` are derivatives with
    respect to natural time.

    Attributes
    ----------
    t : ndarray
        Integrator step times (``time_unit``).
    y : ndarray
        Model states at ``t``, shape ``(NSTATE, len(t))`` (model coordinates).
    psi : ndarray
        Reduced states ``(ψ_S, ψ_A, dψ_S/dt̂, dψ_A/dt̂)`` at ``t``, shape ``(4, len(t))``.
    t_snap, t_snap_natural : float or None
        First upward zero crossing of ψ_S (None only for a custom window that ends before it).
    mu_snap : float or None
        μ at the snap.
    window : tuple of float
        The window of the maximum, ``(start, end)`` in ``time_unit``.
    window_name : str
        ``"to-snap"``, ``"through-snap"`` or ``"custom"``.
    max_abs_psi_a : float
        max |ψ_A| over the window (dense output + root of dψ_A/dt̂).
    t_max : float
        Time of that maximum (``time_unit``).
    amplification : float or None
        ``max|ψ_A| / ψ_A⁰`` (None if ψ_A⁰ = 0).
    growth : float or None
        ``max|ψ_A| / δα̂`` (None if δα̂ = 0; signed by δα̂).
    rate, rate_natural : float
        The unloading rate per ``time_unit`` and per natural time.
    protocol, model, time_unit, method : str
    trajectory : Trajectory or None
        Dense solution (natural time), reference method only.
    """

    t: np.ndarray
    y: np.ndarray
    psi: np.ndarray
    t_snap: float | None
    t_snap_natural: float | None
    mu_snap: float | None
    window: tuple
    window_name: str
    max_abs_psi_a: float
    t_max: float
    amplification: float | None
    growth: float | None
    rate: float
    rate_natural: float
    mu0: float
    dalpha: float
    psi_a0: float
    phase: float
    protocol: str
    model: str
    time_unit: str
    method: str
    trajectory: Trajectory | None = None

    def summary(self) -> dict:
        """JSON-able scalars (no arrays, no NaN)."""
        keys = (
            "max_abs_psi_a",
            "amplification",
            "growth",
            "t_snap",
            "t_snap_natural",
            "mu_snap",
            "t_max",
            "rate",
            "rate_natural",
            "mu0",
            "dalpha",
            "psi_a0",
            "phase",
            "protocol",
            "model",
            "time_unit",
            "method",
            "window_name",
        )
        out = {k: getattr(self, k) for k in keys}
        out["window"] = list(self.window)
        return out


_DOC_PARAMS = """
    rate : float
        Unloading rate magnitude ``|dμ/dt|`` (> 0) per ``time_unit``: per ``t_osc`` (the
        paper's ``|μ̇|``, default) or per natural time ``t̂ = α √(k/m) t``.
    mu0 : float
        Initial end-shortening (> μ_c, on the stable inverted state).
    dalpha : float
        Imperfection δα̂ = δα/α.
    psi_a0 : float
        Precursor amplitude ψ_A⁰ >= 0 (γ = ψ_A⁰/δα̂).
    phase : float
        Precursor phase φ in radians (see :mod:`truss.dynamics._protocols`).
    protocol : {"rest", "slow-manifold", "ramp"}
    model : {"linear", "quartic", "exact"}
    beta, l0c : float
        β and L0C (defaults 0.110, 0.655).
    alpha : float, optional
        Clamp angle α (radians), exact model only; the exact truss starts on its own equilibrium.
    t_osc : float
        The time unit ``t_osc`` in natural time units (default 9.477).
    time_unit : {"t_osc", "natural"}
        Unit of ``rate``, ``t_ramp``, custom windows and the returned times.
    window : {"to-snap", "through-snap"} or (start, end)
        Window of ``max|ψ_A|``; a pair is in ``time_unit``.
    t_ramp : float
        Ramp duration (``"ramp"`` protocol), in ``time_unit`` (default 1).
"""


def initial_state(rate, *, phase=0.0, **kwargs) -> np.ndarray:
    """The state at ``t = 0`` of an experiment, vectorised over ``rate`` and ``phase``.

    Parameters
    ----------
    rate : float or array_like
        Rate(s) per ``time_unit`` (each > 0).
    phase : float or array_like
        Phase(s) in radians.
    **kwargs
        The other parameters of :func:`simulate` (``mu0``, ``dalpha``, ``psi_a0``, ``protocol``,
        ``model``, ``beta``, ``l0c``, ``alpha``, ``t_osc``, ``time_unit``).

    Returns
    -------
    ndarray
        Shape ``broadcast(rate, phase).shape + (NSTATE,)``, model coordinates, velocities per
        natural time.
    """
    try:
        rates = np.asarray(rate, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"rate must be finite numbers > 0 (got {rate!r})") from None
    bad = ~(np.isfinite(rates) & (rates > 0))
    if rates.size == 0 or np.any(bad):
        raise ParameterError(
            f"rate must be finite numbers > 0 (got {rates[bad].ravel()[:3].tolist() or rate!r})"
        )
    exp = _setup.make_experiment(float(rates.ravel()[0]), phase=0.0, **kwargs)
    return _setup.initial_state(exp, rates / exp.unit_scale, phase)


def simulate(
    rate,
    *,
    mu0=0.35,
    dalpha=0.0,
    psi_a0=0.0,
    phase=0.0,
    protocol="rest",
    model="linear",
    beta=0.110,
    l0c=0.655,
    alpha=None,
    t_osc=9.477,
    time_unit="t_osc",
    window="through-snap",
    t_ramp=1.0,
    rtol=1e-10,
    atol=1e-12,
    method="reference",
    integrator="DOP853",
) -> SimulationResult:
    """Integrate one unloading experiment from the inverted state through the snap.

    Parameters
    ----------
    {params}
    rtol, atol : float
        Integrator tolerances.
    method : {"reference", "fast"}
        ``"reference"``: SciPy ``solve_ivp``; ``"fast"``: the compiled path
        (:mod:`truss.dynamics._fast`) when available.
    integrator : str
        ``solve_ivp`` method of the reference path (``"DOP853"`` default; ``"Radau"``/``"BDF"``/
        ``"LSODA"`` use the generated Jacobian).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        For invalid input (rate <= 0, μ0 at or below the instability, non-finite values, a
        window that ends before it begins, ...).
    """
    method = as_choice("method", method, METHODS)
    integrator = as_choice("integrator", integrator, INTEGRATORS)
    for name, tol in (("rtol", rtol), ("atol", atol)):
        as_in_range(name, tol, 0.0, 1e-2, lo_open=True)
    exp = _setup.make_experiment(
        rate,
        mu0=mu0,
        dalpha=dalpha,
        psi_a0=psi_a0,
        phase=phase,
        protocol=protocol,
        model=model,
        beta=beta,
        l0c=l0c,
        alpha=alpha,
        t_osc=t_osc,
        time_unit=time_unit,
        window=window,
        t_ramp=t_ramp,
    )
    y0 = _setup.initial_state(exp)
    if method == "fast":
        return _simulate_fast(exp, y0, rtol=rtol, atol=atol)
    traj = integrate(exp, y0, rtol=rtol, atol=atol, integrator=integrator)
    if isinstance(exp.window, tuple):
        w = exp.window
        wname = "custom"
    else:
        w = (0.0, window_end(exp.window, traj.t_snap, exp.t_osc))
        wname = exp.window
    vmax, tmax = max_abs_on(traj, 1, w[0], w[1])
    return _result(exp, traj, traj.t_snap, vmax, tmax, w, wname, "reference")


simulate.__doc__ = simulate.__doc__.replace("{params}", _DOC_PARAMS.strip("\n").lstrip())


def _result(exp, traj, t_snap, vmax, tmax, w, wname, method, t=None, y=None, psi=None):
    s = exp.unit_scale
    if traj is not None:
        t = traj.ts
        y = traj(t)
        psi = traj.reduced(t)
    from ._protocols import mu_of_t

    return SimulationResult(
        t=np.asarray(t) / s,
        y=np.asarray(y),
        psi=np.asarray(psi),
        t_snap=None if t_snap is None else t_snap / s,
        t_snap_natural=t_snap,
        mu_snap=None
        if t_snap is None
        else float(mu_of_t(t_snap, exp.mu0, exp.rate_natural, exp.protocol, exp.t_ramp_natural)),
        window=(w[0] / s, w[1] / s),
        window_name=wname,
        max_abs_psi_a=vmax,
        t_max=tmax / s,
        amplification=vmax / exp.psi_a0 if exp.psi_a0 > 0 else None,
        growth=vmax / exp.dalpha if exp.dalpha != 0 else None,
        rate=exp.rate_natural * s,
        rate_natural=exp.rate_natural,
        mu0=exp.mu0,
        dalpha=exp.dalpha,
        psi_a0=exp.psi_a0,
        phase=exp.phase,
        protocol=exp.protocol,
        model=exp.model,
        time_unit=exp.time_unit,
        method=method,
        trajectory=traj,
    )


def _simulate_fast(exp, y0, *, rtol, atol):
    try:
        from . import _fast
    except ImportError:  # pragma: no cover - D2's module is part of the package
        raise ParameterError("method='fast' is not available; use method='reference'") from None
    custom = isinstance(exp.window, tuple)
    out = _fast.integrate_fast(
        exp.model,
        y0,
        exp.params(exp.mu0),
        mu0=exp.mu0,
        rate_natural=exp.rate_natural,
        protocol=exp.protocol,
        t_ramp=exp.t_ramp_natural,
        window=exp.window,
        t_osc=exp.t_osc,
        rtol=rtol,
        atol=atol,
        require_snap=not custom,
        t_end=exp.window[1]
        if custom
        else t_stop(exp.mu0, exp.rate_natural, exp.protocol, exp.t_ramp_natural),
    )
    t_snap = float(out["t_snap"]) if out["snapped"] else None
    w = exp.window if custom else (0.0, float(out["window_end"]))
    t = np.array([0.0, float(out["t_final"])])
    y = np.column_stack([y0, out["y_final"]])
    psi = np.asarray(exp.to_reduced(y, exp.mu0))
    return _result(
        exp,
        None,
        t_snap,
        float(out["max_abs_psi_a"]),
        float(out["t_max"]),
        w,
        "custom" if custom else exp.window,
        "fast",
        t=t,
        y=y,
        psi=psi,
    )


@dataclass(frozen=True)
class PhaseEnvelope:
    """The maximum over precursor phases of ``max|ψ_A|`` (the paper's appendix B envelope).

    Attributes
    ----------
    phases : ndarray
        The phase grid (radians).
    max_abs_psi_a : ndarray
        ``max|ψ_A|`` for each grid phase.
    envelope : float
        Maximum over phases (refined by bounded scalar maximisation around the best grid point).
    best_phase : float
        The maximising phase (radians).
    amplification, growth : float or None
        ``envelope/ψ_A⁰`` and ``envelope/δα̂``.
    """

    phases: np.ndarray
    max_abs_psi_a: np.ndarray
    envelope: float
    best_phase: float
    amplification: float | None
    growth: float | None


def phase_envelope(rate, *, nphase: int = 16, refine: bool = True, **kwargs) -> PhaseEnvelope:
    """Max over the precursor phase of ``max|ψ_A|`` at one rate.

    Parameters
    ----------
    rate : float
        Rate per ``time_unit`` (see :func:`simulate`).
    nphase : int
        Number of equally spaced phases in ``[0, 2π)`` (>= 2).
    refine : bool
        Refine the maximum with ``scipy.optimize.minimize_scalar`` (bounded, ±one grid spacing).
    **kwargs
        Passed to :func:`simulate` (``psi_a0`` > 0 for the phase to matter).
    """
    from scipy.optimize import minimize_scalar

    nphase = as_int_in_range("nphase", nphase, 2, 100000)
    kwargs.pop("phase", None)
    phases = np.linspace(0.0, 2 * np.pi, nphase, endpoint=False)

    def val(ph):
        return simulate(rate, phase=float(ph), **kwargs).max_abs_psi_a

    vals = np.array([val(p) for p in phases])
    i = int(np.argmax(vals))
    best, best_phase = float(vals[i]), float(phases[i])
    if refine and kwargs.get("psi_a0", 0.0) > 0:
        dp = phases[1] - phases[0]
        res = minimize_scalar(
            lambda p: -val(p),
            bounds=(best_phase - dp, best_phase + dp),
            method="bounded",
            options={"xatol": 1e-6},
        )
        if -res.fun > best:
            best, best_phase = float(-res.fun), float(res.x % (2 * np.pi))
    psi_a0 = kwargs.get("psi_a0", 0.0)
    dalpha = kwargs.get("dalpha", 0.0)
    return PhaseEnvelope(
        phases=phases,
        max_abs_psi_a=vals,
        envelope=best,
        best_phase=best_phase,
        amplification=best / psi_a0 if psi_a0 else None,
        growth=best / dalpha if dalpha else None,
    )
