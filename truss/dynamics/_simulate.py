"""Public simulation API: :func:`simulate`, :func:`initial_state`, :func:`phase_envelope`."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from .. import codegen
from .._display import block, number, per_time
from ..validation import ParameterError, as_int_in_range
from ._experiment import Experiment, as_experiment
from ._fast import run_fast
from ._protocols import at_window_end, mu_of_t
from ._reference import Trajectory, integrate, max_abs_on

__all__ = [
    "ERROR_KEYS",
    "SimulationResult",
    "simulate",
    "initial_state",
    "phase_envelope",
    "PhaseEnvelope",
]

#: The headline values of a result that carry an estimate of their integration error.
ERROR_KEYS: tuple[str, ...] = (
    "max_abs_psi_a",
    "t_snap",
    "mu_snap",
    "t_max",
    "amplification",
    "growth",
)


@dataclass(frozen=True)
class SimulationResult:
    """Outcome of one unloading experiment: its outputs, the experiment, the error estimates.

    What was run (rate, start, imperfection, precursor, protocol, window, model, tolerances,
    method, ``time_unit``) is the :attr:`experiment`'s: ``res.experiment.rate`` and so on. Times
    are in its ``time_unit`` (``"t_osc"``: the paper's ``t̃ = t̂/t_osc``; ``"natural"``: ``t̂``);
    the ``*_natural`` values are in natural time. Velocities in ``y``/``psi`` are derivatives
    with respect to natural time.

    Attributes
    ----------
    t : ndarray
        Integrator step times (``time_unit``); on the fast path only the start and the end of
        the run.
    y : ndarray
        Model states at ``t``, shape ``(NSTATE, len(t))`` (model coordinates).
    psi : ndarray
        Reduced states ``(ψ_S, ψ_A, dψ_S/dt̂, dψ_A/dt̂)`` at ``t``, shape ``(4, len(t))``.
    t_snap, t_snap_natural : float or None
        First upward zero crossing of ψ_S, in ``time_unit`` and in natural time (None only for
        a window pair that ends before it).
    mu_snap : float or None
        μ at the snap (dimensionless).
    window : tuple of float
        The window of the maximum, ``(start, end)`` in ``time_unit`` (the end of a named
        window is located on the trajectory).
    max_abs_psi_a : float
        max |ψ_A| over the window (dense output + root of dψ_A/dt̂; ψ_A in units of α).
    t_max : float
        Time of that maximum (``time_unit``).
    at_window_end : bool
        The maximum lies on the window's end (``t_max`` equals it to within the root
        tolerance): ``|ψ_A|`` was still growing when the window closed, so the value measures
        the window rather than the physics.
    amplification : float or None
        ``max|ψ_A| / ψ_A⁰`` (dimensionless; None if ψ_A⁰ = 0).
    growth : float or None
        ``max|ψ_A| / δα̂`` (dimensionless; None if δα̂ = 0; signed by δα̂).
    experiment : Experiment
        The experiment that produced the result.
    trajectory : Trajectory or None
        Dense solution (natural time), reference method only.
    errors : dict
        Estimated integration error of each headline value, by name (:data:`ERROR_KEYS`:
        ``"max_abs_psi_a"``, ``"t_snap"``, ``"mu_snap"``, ``"t_max"``, ``"amplification"``,
        ``"growth"``; in the value's unit, times in ``time_unit``): ``2 |value(tol) -
        value(tol/100)|`` from a second run at hundredfold tighter tolerances
        (:meth:`Experiment.tightened`, :meth:`Experiment.estimated_error`), a bound of the
        error of this run when the integration converges (measured against rtol 1e-13 on 1728
        values: 1.6 to 2.6 times the actual error in 98% of them, one at 0.42;
        tests/test_error_estimates.py). With ``Experiment.error_estimate`` (the default) it
        holds every key, None where the value itself is None (no precursor, no imperfection,
        no snap in a window pair); without an estimate (``error_estimate=False``) it is empty,
        so ``errors.get(name)`` is None.
    """

    t: np.ndarray
    y: np.ndarray
    psi: np.ndarray
    t_snap: float | None
    t_snap_natural: float | None
    mu_snap: float | None
    window: tuple
    max_abs_psi_a: float
    t_max: float
    at_window_end: bool
    amplification: float | None
    growth: float | None
    experiment: Experiment
    trajectory: Trajectory | None = None
    errors: dict = dataclasses.field(default_factory=dict)

    def __repr__(self) -> str:
        exp, e = self.experiment, self.errors
        unit = exp.time_unit if exp.time_unit == "t_osc" else "natural time"
        end = "  (at the window's end: still growing)" if self.at_window_end else ""
        integrator = "DOP853" if exp.method == "fast" else exp.integrator
        return block(
            f"SimulationResult ({exp.model} model, {exp.protocol} start, {exp.method} path)",
            [
                ("rate", f"|μ̇| = {number(exp.rate)} {per_time(exp.time_unit)}"),
                (
                    "start",
                    f"μ0 = {number(exp.mu0)}, δα̂ = {number(exp.dalpha)}, "
                    f"ψ_A⁰ = {number(exp.psi_a0)}, phase = {number(exp.phase, digits=4)} rad",
                ),
                (
                    "window",
                    f"{_window_name(exp)}: [{number(self.window[0], digits=5)}, "
                    f"{number(self.window[1], digits=5)}] {unit}",
                ),
                ("max|ψ_A|", number(self.max_abs_psi_a, e.get("max_abs_psi_a")) + end),
                ("t_max", f"{number(self.t_max, e.get('t_max'))} {unit}"),
                None
                if self.amplification is None
                else ("amplification", number(self.amplification, e.get("amplification"))),
                None if self.growth is None else ("growth", number(self.growth, e.get("growth"))),
                None
                if self.t_snap is None
                else (
                    "snap",
                    f"t = {number(self.t_snap, e.get('t_snap'))} {unit}, "
                    f"μ = {number(self.mu_snap, e.get('mu_snap'))}",
                ),
                ("tolerance", f"rtol = {exp.rtol:.2g}, atol = {exp.atol:.2g} ({integrator})"),
                ("errors", "estimated (± above)" if e else "not estimated"),
            ],
        )

    def summary(self) -> dict:
        """JSON-able scalars (no arrays, no NaN): the values, ``at_window_end``, the
        experiment's rate, start, protocol, model, time unit, method and window, and the error
        estimates ``<name>_error`` (None without an estimate)."""
        exp = self.experiment
        out = {
            k: getattr(self, k)
            for k in (
                "max_abs_psi_a",
                "amplification",
                "growth",
                "t_snap",
                "t_snap_natural",
                "mu_snap",
                "t_max",
                "at_window_end",
            )
        }
        out.update(
            rate=exp.rate,
            rate_natural=exp.rate_natural,
            **{k: getattr(exp, k) for k in ("mu0", "dalpha", "psi_a0", "phase", "protocol")},
            **{k: getattr(exp, k) for k in ("model", "time_unit", "method")},
            window_name=_window_name(exp),
            window=list(self.window),
        )
        for k in ERROR_KEYS:
            out[f"{k}_error"] = self.errors.get(k)
        return out


def _window_name(exp: Experiment) -> str:
    """The experiment's named window, or ``"custom"`` for a window pair."""
    return "custom" if isinstance(exp.window, tuple) else exp.window


def initial_state(rate=None, /, *, phase=None, **kwargs) -> np.ndarray:
    """The state at ``t = 0`` of an experiment, vectorised over ``rate`` and ``phase``.

    Parameters
    ----------
    rate : float, array_like or Experiment
        Rate(s) per ``time_unit`` (each > 0), or an :class:`Experiment` (its rate and phase are
        used unless ``phase`` is given).
    phase : float or array_like, optional
        Phase(s) in radians (default: the experiment's, 0 for a keyword call).
    **kwargs
        Fields of :class:`Experiment` (``mu0``, ``dalpha``, ``psi_a0``, ``protocol``, ``model``,
        ``beta``, ``l0c``, ``alpha``, ``t_osc``, ``time_unit``), or changes to the given one.

    Returns
    -------
    ndarray
        Shape ``broadcast(rate, phase).shape + (NSTATE,)``, model coordinates, velocities per
        natural time.
    """
    if isinstance(rate, Experiment):
        exp = as_experiment(rate, kwargs)
        return exp.initial_states(None, phase)
    try:
        rates = np.asarray(rate, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"rate must be finite numbers > 0 (got {rate!r})") from None
    bad = ~(np.isfinite(rates) & (rates > 0))
    if rates.size == 0 or np.any(bad):
        raise ParameterError(
            f"rate must be finite numbers > 0 (got {rates[bad].ravel()[:3].tolist() or rate!r})"
        )
    exp = as_experiment(float(rates.ravel()[0]), {**kwargs, "phase": 0.0})
    return exp.initial_states(rates / exp.unit_scale, 0.0 if phase is None else phase)


def simulate(experiment=None, /, **kwargs) -> SimulationResult:
    """Integrate one unloading experiment from the inverted state through the snap.

    Parameters
    ----------
    experiment : Experiment or float
        The experiment, or its rate ``|dμ/dt| > 0`` per ``time_unit`` (the paper's ``|μ̇|`` per
        ``t_osc`` by default) with the other fields given as keywords.
    **kwargs
        Fields of :class:`Experiment` (a new experiment, or changes to the given one): ``rate``,
        ``mu0``, ``dalpha``, ``psi_a0``, ``phase``, ``protocol``, ``t_ramp``, ``window``,
        ``model``, ``beta``, ``l0c``, ``alpha``, ``t_osc``, ``time_unit``, ``rtol``, ``atol``,
        ``method`` (``"reference"``: SciPy ``solve_ivp``; ``"fast"``: the compiled core) and
        ``integrator``, ``error_estimate``. ``simulate(0.05, dalpha=1e-3)`` and
        ``simulate(Experiment(rate=0.05, dalpha=1e-3))`` give bit-identical results.

    Returns
    -------
    SimulationResult
        With ``error_estimate`` (the default) its ``errors`` come from a second run of the
        same experiment at hundredfold tighter tolerances; the values are those of the first.

    Raises
    ------
    ParameterError
        For invalid input (rate <= 0, μ0 at or below the instability, non-finite values, a
        window that ends before it begins, an unknown field, ...).
    """
    exp = as_experiment(experiment, kwargs)
    exp.rate_natural  # noqa: B018 - a simulation needs a rate: ParameterError if missing
    res = _simulate_once(exp)
    if not exp.error_estimate:
        return res
    fine = _simulate_once(exp.tightened())
    errors = {}
    for key in ERROR_KEYS:
        a, b = getattr(res, key), getattr(fine, key)
        errors[key] = None if a is None or b is None else float(exp.estimated_error(a, b))
    return dataclasses.replace(res, errors=errors)


def _simulate_once(exp):
    """The result of one run of ``exp`` (no error estimate)."""
    if exp.method == "fast":
        return _simulate_fast(exp)
    traj = integrate(exp)
    window = exp.window_natural
    w = window if isinstance(window, tuple) else (0.0, traj.t_window)
    vmax, tmax = max_abs_on(traj, 1, w[0], w[1])
    return _result(exp, traj, traj.t_snap, vmax, tmax, w)


def _result(exp, traj, t_snap, vmax, tmax, w, t=None, y=None, psi=None):
    s = exp.unit_scale
    if traj is not None:
        t = traj.ts
        y = traj(t)
        psi = traj.reduced(t)
    mu_snap = None
    if t_snap is not None:
        mu_snap = float(
            mu_of_t(t_snap, exp.mu0, exp.rate_natural, exp.protocol, exp.t_ramp_natural)
        )
    return SimulationResult(
        t=np.asarray(t) / s,
        y=np.asarray(y),
        psi=np.asarray(psi),
        t_snap=None if t_snap is None else t_snap / s,
        t_snap_natural=t_snap,
        mu_snap=mu_snap,
        window=(w[0] / s, w[1] / s),
        max_abs_psi_a=vmax,
        t_max=tmax / s,
        at_window_end=bool(at_window_end(tmax, w[1])),
        amplification=vmax / exp.psi_a0 if exp.psi_a0 > 0 else None,
        growth=vmax / exp.dalpha if exp.dalpha != 0 else None,
        experiment=exp,
        trajectory=traj,
    )


def _simulate_fast(exp):
    out = run_fast(exp)
    custom = isinstance(exp.window, tuple)
    t_snap = float(out["t_snap"]) if out["snapped"] else None
    w = exp.window_natural if custom else (0.0, float(out["window_end"]))
    t = np.array([0.0, float(out["t_final"])])
    y0 = exp.y0
    y = np.empty((y0.size, 2))
    y[:, 0] = y0
    y[:, 1] = out["y_final"]
    psi = y if codegen.is_reduced(exp.model) else np.asarray(exp.to_reduced(y, exp.mu0))
    vmax, tmax = float(out["max_abs_psi_a"]), float(out["t_max"])
    return _result(exp, None, t_snap, vmax, tmax, w, t=t, y=y, psi=psi)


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
        ``envelope/ψ_A⁰`` and ``envelope/δα̂`` (dimensionless).
    experiment : Experiment
        The experiment whose phase was varied (its own phase is not used).
    """

    phases: np.ndarray
    max_abs_psi_a: np.ndarray
    envelope: float
    best_phase: float
    amplification: float | None
    growth: float | None
    experiment: Experiment

    def __repr__(self) -> str:
        return block(
            f"PhaseEnvelope (max over {len(self.phases)} precursor phases)",
            [
                ("envelope", f"max|ψ_A| = {number(self.envelope)}"),
                ("best phase", f"{number(self.best_phase, digits=5)} rad"),
                None
                if self.amplification is None
                else ("amplification", number(self.amplification)),
                None if self.growth is None else ("growth", number(self.growth)),
                (
                    "per phase",
                    f"{number(float(min(self.max_abs_psi_a)))} … "
                    f"{number(float(max(self.max_abs_psi_a)))}",
                ),
            ],
        )


def phase_envelope(
    experiment=None, /, *, nphase: int = 16, refine: bool = True, **kwargs
) -> PhaseEnvelope:
    """Max over the precursor phase of ``max|ψ_A|`` at one rate.

    Parameters
    ----------
    experiment : Experiment or float
        The experiment (its phase is ignored), or its rate per ``time_unit`` with the other
        fields as keywords (see :func:`simulate`).
    nphase : int
        Number of equally spaced phases in ``[0, 2π)`` (>= 2).
    refine : bool
        Refine the maximum with ``scipy.optimize.minimize_scalar`` (bounded, ±one grid spacing).
    **kwargs
        Fields of :class:`Experiment` (``psi_a0`` > 0 for the phase to matter).
    """
    nphase = as_int_in_range("nphase", nphase, 2, 100000)
    kwargs.pop("phase", None)
    exp = as_experiment(experiment, kwargs)
    phases = np.linspace(0.0, 2 * np.pi, nphase, endpoint=False)

    def val(ph):
        return simulate(exp.replace(phase=float(ph), error_estimate=False)).max_abs_psi_a

    vals = np.array([val(p) for p in phases])
    i = int(np.argmax(vals))
    best, best_phase = float(vals[i]), float(phases[i])
    if refine and exp.psi_a0 > 0:
        dp = phases[1] - phases[0]
        res = minimize_scalar(
            lambda p: -val(p),
            bounds=(best_phase - dp, best_phase + dp),
            method="bounded",
            options={"xatol": 1e-6},
        )
        if -res.fun > best:
            best, best_phase = float(-res.fun), float(res.x % (2 * np.pi))
    return PhaseEnvelope(
        phases=phases,
        max_abs_psi_a=vals,
        envelope=best,
        best_phase=best_phase,
        amplification=best / exp.psi_a0 if exp.psi_a0 else None,
        growth=best / exp.dalpha if exp.dalpha else None,
        experiment=exp,
    )
