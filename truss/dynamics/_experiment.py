"""The unloading experiment: one immutable, validated description carried through a computation.

An :class:`Experiment` holds everything that defines an unloading experiment of the truss:
the truss (model level, β, L0C, the clamp angle α of the exact model, the time unit t_osc),
the loading (μ0, the rate and the start protocol), the imperfection and the precursor, the
window of the reported maximum, and the numerical settings. Every public entry point
(:func:`truss.dynamics.simulate`, :func:`~truss.dynamics.critical_rate`,
:func:`~truss.dynamics.phase_envelope`, :func:`truss.sweeps.sweep`,
:func:`truss.rod.compare_with_truss` and the command line) builds one from its keywords or
accepts one; the model's parameter vector, coefficients and start state are derived once per
object.

The definitions of the protocols, the precursor and the windows are in
:mod:`truss.dynamics._protocols` (see the *Conventions* page of the documentation).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property, partial

import numpy as np

from .. import codegen, statics
from ..constants import BETA, L0C, T_OSC
from ..validation import (
    ALPHA_MIN,
    ATOL_MIN,
    ATOL_RANGE,
    BETA_RANGE,
    DALPHA_MAX,
    L0C_RANGE,
    MU0_MAX,
    PSI_A0_MAX,
    RATE_RANGE_T_OSC,
    RTOL_RANGE,
    T_OSC_RANGE,
    T_RAMP_MAX_UNLOADINGS,
    T_RAMP_MIN_T_OSC,
    ParameterError,
    as_beta,
    as_choice,
    as_finite,
    as_in_range,
    as_l0c,
    as_nonnegative,
    as_positive,
    as_positive_in_range,
)
from ._core import core_arguments
from ._protocols import DEFAULT_WINDOW, MU_STOP, PROTOCOLS, T_STOP_EXTRA, WINDOWS, t_stop
from ._setup import initial_state, start_state

__all__ = ["Experiment", "TIME_UNITS", "METHODS", "INTEGRATORS", "as_experiment"]

#: Time units of rates and times in the API: the paper's ``t̃ = t̂/t_osc`` or natural time ``t̂``.
TIME_UNITS: tuple[str, ...] = ("t_osc", "natural")
#: Integration paths: SciPy ``solve_ivp`` or the compiled core.
METHODS: tuple[str, ...] = ("reference", "fast")
#: ``solve_ivp`` methods of the reference path.
INTEGRATORS: tuple[str, ...] = ("DOP853", "RK45", "Radau", "BDF", "LSODA")
#: Smallest ``rtol`` of an error-estimate run (SciPy raises smaller values to ``100 ε``).
RTOL_FLOOR: float = 100 * float(np.finfo(float).eps)
#: The error estimate: ``ERROR_SAFETY |value(tol) - value(tol / ERROR_TIGHTENING)|``.
ERROR_TIGHTENING: float = 100.0
ERROR_SAFETY: float = 2.0
#: A window pair ends no later than this many times the protocol's stop time
#: ``(μ0 - MU_STOP)/rate + T_STOP_EXTRA`` (natural time).
WINDOW_MAX_UNLOADINGS: float = 10.0


def _option(
    help: str,
    *,
    check=None,
    choices=None,
    unit: str = "1",
    flag: str | None = None,
    describe: dict | None = None,
    switch: bool = False,
    cli: bool = True,
) -> dict:
    """The metadata of an :class:`Experiment` field: its unit and its command-line option,
    from which :mod:`truss.cli` builds the option of every command taking an experiment.

    Parameters
    ----------
    help : str
        The option's help text; ``{default}`` stands for the command's default of the field
        (the field's own default unless the command has another, e.g. the critical rate's
        ``protocol = "adiabatic"``).
    check : callable, optional
        ``check(name, value)``: the option's allowed range, a :mod:`truss.validation` check.
    choices : tuple of str, optional
        The allowed values of a string field.
    unit : str
        The unit of the value: ``"1"`` (dimensionless), ``"rad"``, ``"natural time"``,
        ``"time_unit"`` or ``"1/time_unit"`` (per ``time_unit``).
    flag : str, optional
        The option's name, ``--`` and the field's name with ``-`` for ``_`` by default.
    describe : dict, optional
        How the help text describes a default value (e.g. ``"linear"`` as ``"linear: the
        paper's dyn1B/dyn2B"``).
    switch : bool
        A flag without a value that sets the field to False (``--no-error-estimate``).
    cli : bool
        False for a field that is not a command-line option.
    """
    return {
        "help": help,
        "check": check,
        "choices": choices,
        "unit": unit,
        "flag": flag,
        "describe": describe or {},
        "switch": switch,
        "cli": cli,
    }


def _in_range(lo=None, hi=None, **open_ends):
    """``check(name, value)``: :func:`~truss.validation.as_in_range` on ``[lo, hi]``."""
    return partial(as_in_range, lo=lo, hi=hi, **open_ends)


@dataclass(frozen=True)
class Experiment:
    """An unloading experiment of the truss, validated on construction.

    Values are kept as the user gave them (in ``time_unit``); the ``*_natural`` properties give
    them in natural time ``t̂ = α √(k/m) t``, the time of the equations of motion.

    Parameters
    ----------
    rate : float, optional
        Unloading rate ``|dμ/dt| > 0`` per ``time_unit`` (the paper's ``|μ̇|`` per ``t_osc`` by
        default), in 1e-5 … 1e3 per t_osc. Optional only for computations that choose the rate
        themselves (the critical rate, a sweep's rate axis).
    mu0 : float
        Initial end-shortening μ0 = δl/(α² l) (dimensionless), above the loss of stability of
        the inverted state (μ_c for the paper's truss), at most 20.
    dalpha : float
        Imperfection δα̂ = δα/α (dimensionless; the clamps are at α(1 ± δα̂/2)), |δα̂| <= 1.
    psi_a0 : float
        Precursor amplitude ψ_A⁰ in [0, 1000] (an angle in units of α; γ = ψ_A⁰/δα̂).
    phase : float
        Precursor phase φ in radians.
    protocol : {"rest", "slow-manifold", "adiabatic", "ramp"}
        Start protocol.
    t_ramp : float
        Ramp duration of the ``"ramp"`` protocol, in ``time_unit`` (> 0, at most 10 unloading
        times ``(μ0 - MU_STOP)/rate``).
    window : str or (float, float)
        Window of the reported ``max|ψ_A|``: a named window (default ``"first-stroke"``, up to
        the end of the snap stroke; see :mod:`truss.dynamics._protocols`) or ``(start, end)``
        in ``time_unit`` (ending no later than :data:`WINDOW_MAX_UNLOADINGS` = 10 times the
        time at which μ reaches ``MU_STOP``, plus ``T_STOP_EXTRA``).
    model : {"linear", "quartic", "exact"}
        Model level: the paper's linear-in-ψ_A equations, the full quartic reduced model, or the
        exact truss at finite α.
    beta, l0c : float
        β = 3B/(α² k l0²) in [1e-3, 1] and L0C = l0c/l0 in [0.05, 4] (dimensionless; see
        :mod:`truss.validation` for the measurements behind the ranges).
    alpha : float, optional
        Clamp angle α in radians, in [1e-3, 1) (:data:`~truss.validation.ALPHA_MIN`); required
        by, and only by, the exact model.
    t_osc : float
        The time unit t_osc in natural time units, in [0.1, 1000] (the paper's 9.477).
    time_unit : {"t_osc", "natural"}
        Unit of ``rate``, ``t_ramp``, a window pair and of the times reported.
    rtol, atol : float
        Integrator tolerances (SciPy's error norm, both paths): rtol in [1e-15, 1e-2], atol in
        [1e-30, 1e-2] (:data:`truss.validation.RTOL_RANGE`, :data:`~truss.validation.ATOL_RANGE`).
    method : {"reference", "fast"}
        SciPy ``solve_ivp`` or the compiled core (``truss._odecore``).
    integrator : {"DOP853", "RK45", "Radau", "BDF", "LSODA"}
        ``solve_ivp`` method of the reference path (the implicit ones use the generated
        Jacobian).
    error_estimate : bool
        Estimate the integration error of every headline value (``max|ψ_A|``, ``t_snap``,
        ``μ_snap``, ``t_max``, the amplification and the growth) from a second run at
        hundredfold tighter tolerances (:meth:`tightened`, :meth:`estimated_error`; about 2.8
        times the cost); False for inner loops that only need the values.

    Raises
    ------
    ParameterError
        For any value outside its range; the message names the parameter and the range.

    Examples
    --------
    >>> from truss import Experiment, simulate
    >>> exp = Experiment(rate=0.05, dalpha=1e-3, protocol="slow-manifold")
    >>> faster = exp.replace(rate=0.5)
    """

    # Each field's metadata (_option) is its unit and its command-line option (truss.cli).
    rate: float | None = dataclasses.field(
        default=None,
        metadata=_option(
            "unloading rate |dmu/dt| > 0, per --time-unit (per t_osc by default); required "
            "unless --experiment gives it",
            check=as_positive,
            unit="1/time_unit",
        ),
    )
    mu0: float = dataclasses.field(
        default=0.35,
        metadata=_option(
            f"initial end-shortening, > mu_c and <= {MU0_MAX:g} (default {{default}})",
            check=_in_range(None, MU0_MAX),
        ),
    )
    dalpha: float = dataclasses.field(
        default=0.0,
        metadata=_option(
            "imperfection dalpha = delta alpha / alpha, "
            f"|dalpha| <= {DALPHA_MAX:g} (default {{default}})",
            check=_in_range(-DALPHA_MAX, DALPHA_MAX),
        ),
    )
    psi_a0: float = dataclasses.field(
        default=0.0,
        metadata=_option(
            f"precursor amplitude psi_A^0 in [0, {PSI_A0_MAX:g}] (default {{default}})",
            check=_in_range(0.0, PSI_A0_MAX),
        ),
    )
    phase: float = dataclasses.field(
        default=0.0,
        metadata=_option(
            "precursor phase in radians (default {default})", check=as_finite, unit="rad"
        ),
    )
    protocol: str = dataclasses.field(
        default="rest",
        metadata=_option(
            "start protocol (default {default})",
            choices=PROTOCOLS,
            describe={
                "slow-manifold": "slow-manifold (no start-up oscillation to first order in the "
                "rate)",
                "adiabatic": "adiabatic (the protocol-free start: no start-up oscillation)",
            },
        ),
    )
    t_ramp: float = dataclasses.field(
        default=1.0,
        metadata=_option(
            "ramp duration for --protocol ramp, in --time-unit (default {default})",
            check=as_positive,
            unit="time_unit",
        ),
    )
    window: str | tuple = dataclasses.field(
        default=DEFAULT_WINDOW,
        metadata=_option(
            "window of max |psi_A| (default {default}; unstable-region: to mu = b1/b2, after "
            "which f > 0; to-zero: to mu = 0; to-snap; through-snap: to t_snap + one t_osc)",
            choices=WINDOWS,
            unit="time_unit",
            describe={
                "first-stroke": "first-stroke: to the first maximum of psi_S after the snap, "
                "the end of the snap stroke"
            },
        ),
    )
    model: str = dataclasses.field(
        default="linear",
        metadata=_option(
            "model level (default {default})",
            choices=codegen.MODELS,
            describe={"linear": "linear: the paper's dyn1B/dyn2B"},
        ),
    )
    beta: float = dataclasses.field(
        default=BETA,
        metadata=_option(
            f"beta, in [{BETA_RANGE[0]:g}, {BETA_RANGE[1]:g}] (default {{default}})",
            check=as_beta,
        ),
    )
    l0c: float = dataclasses.field(
        default=L0C,
        metadata=_option(
            f"L0C, in [{L0C_RANGE[0]:g}, {L0C_RANGE[1]:g}] (default {{default}})", check=as_l0c
        ),
    )
    alpha: float | None = dataclasses.field(
        default=None,
        metadata=_option(
            f"clamp angle alpha in radians, in [{ALPHA_MIN:g}, 1) (exact model only)",
            check=_in_range(ALPHA_MIN, 1.0, hi_open=True),
            unit="rad",
        ),
    )
    t_osc: float = dataclasses.field(
        default=T_OSC,
        metadata=_option(
            "the time unit t_osc in natural time units, "
            f"in [{T_OSC_RANGE[0]:g}, {T_OSC_RANGE[1]:g}] (default {{default}})",
            check=partial(as_positive_in_range, lo=T_OSC_RANGE[0], hi=T_OSC_RANGE[1]),
            unit="natural time",
        ),
    )
    time_unit: str = dataclasses.field(
        default="t_osc",
        metadata=_option("unit of rates and times (default {default})", choices=TIME_UNITS),
    )
    rtol: float = dataclasses.field(
        default=1e-10,
        metadata=_option(
            "relative tolerance of DOP853, in [1e-14, 1e-2] (default {default})",
            check=_in_range(1e-14, 1e-2),
        ),
    )
    atol: float = dataclasses.field(
        default=1e-12,
        metadata=_option(
            f"absolute tolerance, in [{ATOL_MIN:g}, 1e-2] (default {{default}})",
            check=_in_range(ATOL_MIN, 1e-2),
        ),
    )
    method: str = dataclasses.field(
        default="reference",
        metadata=_option(
            "SciPy reference path or the compiled fast path (default {default})", choices=METHODS
        ),
    )
    integrator: str = dataclasses.field(
        default="DOP853",
        metadata=_option(
            "solve_ivp method of the reference path (default {default})",
            choices=INTEGRATORS,
            cli=False,
        ),
    )
    error_estimate: bool = dataclasses.field(
        default=True,
        metadata=_option(
            "do not estimate the integration errors (by default every value comes with "
            "<name>_error = 2 |value(tol) - value(tol/100)| from a second run at hundredfold "
            "tighter tolerances)",
            flag="--no-error-estimate",
            switch=True,
        ),
    )

    def __post_init__(self):
        for name, value in _validated(self).items():
            object.__setattr__(self, name, value)
        _check_start(self)

    # ------------------------------------------------------------------ construction
    def replace(self, **changes) -> Experiment:
        """A copy with some fields changed (validated again).

        Raises
        ------
        ParameterError
            For an unknown field name or an invalid value.
        """
        _check_names(changes)
        return dataclasses.replace(self, **changes)

    def tightened(self) -> Experiment:
        """The experiment of the error estimate: ``rtol`` and ``atol`` divided by
        :data:`ERROR_TIGHTENING` (100; ``rtol`` not below :data:`RTOL_FLOOR`, SciPy's floor
        ``100 ε``, ``atol`` not below ``ATOL_MIN``), without an estimate of its own.

        Built once per experiment, so repeated estimates reuse its start state and arguments.
        """
        return self._tightened

    @cached_property
    def _tightened(self) -> Experiment:
        k = ERROR_TIGHTENING
        return self.replace(
            rtol=max(self.rtol / k, RTOL_FLOOR),
            atol=max(self.atol / k, ATOL_MIN),
            error_estimate=False,
        )

    @staticmethod
    def estimated_error(value, tight_value):
        """The error estimate of ``value`` (this experiment's tolerances) from ``tight_value``
        (those of :meth:`tightened`): ``ERROR_SAFETY |value - tight_value|``; vectorised.

        The tight run is about 100 times more accurate, so ``|value - tight_value|`` is the
        error of ``value`` to within a few tens of percent when the integration converges
        (DOP853's global error is not monotonic in the tolerance: a tenfold tightening leaves
        it unchanged often enough that ``|v(tol) - v(tol/10)|`` underestimates it by up to a
        factor 40, measured); the safety factor 2 makes it a bound.
        """
        return ERROR_SAFETY * np.abs(np.asarray(value, dtype=float) - tight_value)

    def as_dict(self) -> dict:
        """The fields as a JSON-able dict (a window pair as a list)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if isinstance(out["window"], tuple):
            out["window"] = list(out["window"])
        return out

    def __getstate__(self):
        # derived values (generated modules, arrays) are rebuilt after unpickling
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def __setstate__(self, state):
        for name, value in state.items():
            object.__setattr__(self, name, value)

    # ------------------------------------------------------------------ units
    @property
    def unit_scale(self) -> float:
        """Natural time per user time unit (``t_osc`` or 1)."""
        return self.t_osc if self.time_unit == "t_osc" else 1.0

    @property
    def rate_natural(self) -> float:
        """``r = |dμ/dt̂|`` per natural time."""
        if self.rate is None:
            raise ParameterError("rate is required (a finite number > 0 per time_unit)")
        return self.rate / self.unit_scale

    @property
    def t_ramp_natural(self) -> float:
        """Ramp duration in natural time."""
        return self.t_ramp * self.unit_scale

    @property
    def window_natural(self):
        """The window: its name, or ``(start, end)`` in natural time."""
        if isinstance(self.window, str):
            return self.window
        s = self.unit_scale
        return (self.window[0] * s, self.window[1] * s)

    # ------------------------------------------------------------------ derived once
    @cached_property
    def module(self):
        """The generated module of the model level (:func:`truss.codegen.load_model`)."""
        return codegen.load_model(self.model)

    @cached_property
    def coefficients(self) -> dict:
        """a0…a4, b1…b4 of the reduced energy at (β, L0C)."""
        return codegen.coefficient_values(self.beta, self.l0c)

    @cached_property
    def _param_template(self) -> tuple[tuple, int]:
        p = codegen.param_vector(
            self.model,
            mu=self.mu0,
            dalpha=self.dalpha,
            beta=self.beta,
            l0c=self.l0c,
            alpha=self.alpha,
        )
        return p, self.module.PARAMS.index("mu")

    def params(self, mu: float) -> tuple:
        """The generated model's parameter tuple (its ``PARAMS`` order) at end-shortening ``mu``."""
        p, i_mu = self._param_template
        p = list(p)
        p[i_mu] = as_finite("mu", mu)
        return tuple(p)

    @property
    def start(self):
        """``(q, dq/dμ, ω_A)`` of the start: the equilibrium at μ0, its slow-manifold direction
        and the antisymmetric angular frequency (per natural time); read-only arrays."""
        return start_state(self)

    @cached_property
    def y0(self) -> np.ndarray:
        """The state at ``t̂ = 0`` (model coordinates, velocities per natural time; read-only)."""
        y = initial_state(self)
        y.setflags(write=False)
        return y

    @cached_property
    def fast_arguments(self):
        """The compiled core's arguments for this experiment (natural time), built once for
        :func:`truss.dynamics.run_fast` (:func:`truss.dynamics._core.core_arguments`)."""
        return core_arguments(self)

    def initial_states(self, rate_natural=None, phase=None) -> np.ndarray:
        """States at ``t̂ = 0`` broadcast over ``rate_natural`` (per natural time) and ``phase``
        (radians); shape ``broadcast + (NSTATE,)``."""
        return initial_state(self, rate_natural, phase)

    # ------------------------------------------------------------------ coordinates
    def to_reduced(self, y, mu: float):
        """Reduced variables (ψ_S, ψ_A, dψ_S/dt̂, dψ_A/dt̂) of a model state at ``mu``."""
        y = np.asarray(y, dtype=float)
        if codegen.is_reduced(self.model):
            return y
        return np.asarray(self.module.to_reduced(y, *self.params(mu)), dtype=float)[:4]

    def from_reduced(self, z, mu: float, dmu: float = 0.0):
        """Model state of reduced variables ``z`` at ``mu`` (``dmu`` = dμ/dt̂)."""
        z = np.asarray(z, dtype=float)
        if codegen.is_reduced(self.model):
            return z
        return np.asarray(self.module.from_reduced(z, *self.params(mu), dmu=dmu), dtype=float)


_FIELDS = tuple(f.name for f in dataclasses.fields(Experiment))


def _check_names(changes) -> None:
    unknown = sorted(set(changes) - set(_FIELDS))
    if unknown:
        raise ParameterError(
            f"unknown experiment parameter(s) {', '.join(unknown)} (allowed: {', '.join(_FIELDS)})"
        )


def _validated(e: Experiment) -> dict:
    """Normalised field values; raises :class:`ParameterError` naming the first bad one."""
    time_unit = as_choice("time_unit", e.time_unit, TIME_UNITS)
    t_osc = as_positive_in_range("t_osc", e.t_osc, *T_OSC_RANGE)
    scale = t_osc if time_unit == "t_osc" else 1.0
    unit = "t_osc" if time_unit == "t_osc" else "natural time"
    v = {"time_unit": time_unit, "t_osc": t_osc}
    v["rate"] = None if e.rate is None else _rate(e.rate, unit, t_osc / scale)
    v["model"] = as_choice("model", e.model, codegen.MODELS)
    v["protocol"] = as_choice("protocol", e.protocol, PROTOCOLS)
    v["mu0"] = as_finite("mu0", e.mu0)
    if v["mu0"] > MU0_MAX:
        raise ParameterError(f"mu0 must be a finite number <= {MU0_MAX:g} (got {e.mu0!r})")
    v["dalpha"] = as_in_range("dalpha", e.dalpha, -DALPHA_MAX, DALPHA_MAX)
    v["psi_a0"] = as_nonnegative("psi_a0", e.psi_a0)
    v["psi_a0"] = as_in_range("psi_a0", v["psi_a0"], 0.0, PSI_A0_MAX)
    v["phase"] = as_finite("phase (radians)", e.phase)
    v["beta"] = as_beta("beta", e.beta)
    v["l0c"] = as_l0c("l0c", e.l0c)
    v["t_ramp"] = as_positive(f"t_ramp (in {time_unit} units)", e.t_ramp)
    if v["protocol"] == "ramp":
        v["t_ramp"] = _t_ramp(v["t_ramp"], v["rate"], v["mu0"], time_unit, t_osc / scale)
    v["alpha"] = _alpha(v["model"], e.alpha)
    v["window"] = _window(e.window, time_unit, scale)
    if isinstance(v["window"], tuple) and v["rate"] is not None:
        t_unload = t_stop(v["mu0"], v["rate"] / scale, v["protocol"], v["t_ramp"] * scale)
        w_max = WINDOW_MAX_UNLOADINGS * t_unload / scale
        if v["window"][1] > w_max:
            raise ParameterError(
                f"window end (in {time_unit} units) must be <= {w_max:.6g}, "
                f"{WINDOW_MAX_UNLOADINGS:g} times the time at which mu reaches {MU_STOP:g} "
                f"(plus {T_STOP_EXTRA:g} natural time units) at this rate (got {v['window'][1]!r})"
            )
    v["rtol"] = as_in_range("rtol", e.rtol, *RTOL_RANGE)
    v["atol"] = as_in_range("atol", e.atol, *ATOL_RANGE)
    v["method"] = as_choice("method", e.method, METHODS)
    v["integrator"] = as_choice("integrator", e.integrator, INTEGRATORS)
    if not isinstance(e.error_estimate, bool | np.bool_):
        raise ParameterError(f"error_estimate must be True or False (got {e.error_estimate!r})")
    v["error_estimate"] = bool(e.error_estimate)
    for f in dataclasses.fields(e):  # a field without a check above: its metadata's
        if f.name not in v:
            v[f.name] = _by_metadata(f, getattr(e, f.name))
    return v


def _by_metadata(f: dataclasses.Field, value):
    """``value`` checked by the field's metadata (its ``check`` or its ``choices``)."""
    m = f.metadata
    if m.get("choices") is not None:
        return as_choice(f.name, value, m["choices"])
    if m.get("check") is not None and value is not None:
        return m["check"](f.name, value)
    return value


def _rate(rate, unit: str, t_osc_in_unit: float) -> float:
    """The rate in its physical range :data:`RATE_RANGE_T_OSC` (per t_osc), in ``unit``."""
    lo, hi = (r / t_osc_in_unit for r in RATE_RANGE_T_OSC)
    x = as_positive(f"rate (per {unit})", rate)
    if not lo <= x <= hi:
        r_lo, r_hi = RATE_RANGE_T_OSC
        extra = "" if unit == "t_osc" else f" ({r_lo:g} to {r_hi:g} per t_osc)"
        raise ParameterError(
            f"rate (per {unit}) must be a finite number in [{lo:.6g}, {hi:.6g}]{extra} "
            f"(got {rate!r})"
        )
    return x


def _t_ramp(t_ramp: float, rate, mu0: float, time_unit: str, t_osc_in_unit: float) -> float:
    """A ramp no longer than :data:`T_RAMP_MAX_UNLOADINGS` unloading times (mu0 - MU_STOP)/rate
    (at the slowest rate of the range when the rate is not given)."""
    r = rate if rate is not None else RATE_RANGE_T_OSC[0] / t_osc_in_unit
    t_max = T_RAMP_MAX_UNLOADINGS * max(mu0 - MU_STOP, 0.0) / r
    t_min = T_RAMP_MIN_T_OSC * t_osc_in_unit
    if t_ramp < t_min:
        raise ParameterError(
            f"t_ramp (in {time_unit} units) must be >= {t_min:.6g} ({T_RAMP_MIN_T_OSC:g} t_osc; "
            f"a shorter ramp is a sudden start: use protocol 'rest') (got {t_ramp!r})"
        )
    if t_ramp > t_max:
        raise ParameterError(
            f"t_ramp (in {time_unit} units) must be <= {t_max:.6g}, {T_RAMP_MAX_UNLOADINGS:g} "
            f"times the unloading time (mu0 - ({MU_STOP:g}))/rate (got {t_ramp!r})"
        )
    return t_ramp


def _alpha(model: str, alpha):
    if model == "exact":
        if alpha is None:
            raise ParameterError("alpha (clamp angle, radians) is required by the exact model")
        alpha = as_positive("alpha (radians)", alpha)
        if not ALPHA_MIN <= alpha < 1.0:
            raise ParameterError(
                f"alpha must be a finite number in [{ALPHA_MIN:g}, 1) radians (got {alpha})"
            )
        return alpha
    if alpha is not None:
        raise ParameterError(
            "alpha is only used by model='exact' (got a value for a reduced model)"
        )
    return None


def _window(window, time_unit: str, scale: float):
    if isinstance(window, str):
        return as_choice("window", window, WINDOWS)
    try:
        w0, w1 = window
    except (TypeError, ValueError):
        raise ParameterError(
            f"window must be one of {WINDOWS} or a pair (start, end) (got {window!r})"
        ) from None
    w0 = as_nonnegative(f"window start (in {time_unit} units)", w0)
    w1 = as_finite(f"window end (in {time_unit} units)", w1)
    if not w1 > w0:
        raise ParameterError(f"window must end after it begins (got start={w0}, end={w1})")
    return (w0, w1)


def _check_start(e: Experiment) -> None:
    """μ0 must lie above the loss of stability of the perfect inverted state."""
    mu_loss, loss = statics.loss_of_inverted_state(e.coefficients)
    if not e.mu0 > mu_loss:
        mu_star, _ = statics.fold_closed_form(e.coefficients)
        what = "mu_c" if loss == "pitchfork" else "mu*"
        raise ParameterError(
            f"mu0 must be > {what} = {mu_loss:.6g} for beta = {e.beta:g}, l0c = {e.l0c:g} (the "
            f"inverted state loses stability there; the symmetric fold is at mu* = "
            f"{mu_star:.6g}); raise mu0, or change beta or l0c (got mu0 = {e.mu0})"
        )


def as_experiment(experiment, kwargs: dict, defaults: dict | None = None) -> Experiment:
    """The experiment of a public call ``f(experiment_or_rate, **kwargs)`` (for entry points
    built on the experiment, in this package and its siblings).

    ``experiment`` is an :class:`Experiment` (``kwargs`` then replace some of its fields), a rate
    (a number: the experiment is built from ``kwargs``, with the entry point's ``defaults`` for
    the fields not given) or None (built from ``kwargs`` and ``defaults``).
    """
    _check_names(kwargs)
    if isinstance(experiment, Experiment):
        return experiment.replace(**kwargs) if kwargs else experiment
    fields = dict(defaults or {})
    fields.update(kwargs)
    if experiment is not None:
        if "rate" in kwargs:
            raise ParameterError("rate given twice (positionally and as rate=)")
        fields["rate"] = experiment
    return Experiment(**fields)
