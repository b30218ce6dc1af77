"""Access to the compiled core ``truss._odecore``: its models, its arguments, one segment.

The layer under the experiments: it converts an experiment's validated fields (read from any
object that has them, :class:`~truss.dynamics.Experiment` in practice) to the core's arguments
(:func:`core_arguments`, cached as :attr:`Experiment.fast_arguments`), and integrates the
adiabatic start's descent (:func:`integrate_segment`), which is not an experiment. Whole
experiments are run by :mod:`truss.dynamics._fast`. Natural time ``t̂ = α √(k/m) t``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._compiled import odecore
from ..validation import ParameterError, as_choice
from ._protocols import T_STOP_EXTRA, t_stop

__all__ = [
    "FAST_MODELS",
    "LAWS",
    "MAX_STEPS",
    "CoreArguments",
    "available_models",
    "check_model",
    "core",
    "core_arguments",
    "core_keywords",
    "core_window",
    "f_coefficients",
    "t_after",
    "readonly",
    "run_core",
]

#: Models of the fast path (their generated headers are always compiled in).
FAST_MODELS: tuple[str, ...] = ("linear", "quartic", "exact")
#: Accepted steps after which a run fails (RuntimeError).
MAX_STEPS: int = 1_000_000

LAWS = {"rest": "linear", "slow-manifold": "linear", "adiabatic": "linear", "ramp": "ramp"}


def core():
    """The compiled core ``truss._odecore`` (method='reference' does not need it)."""
    return odecore()


def available_models() -> tuple[str, ...]:
    """Models compiled into ``truss._odecore`` (a subset of :data:`FAST_MODELS`)."""
    return tuple(m for m in core().models() if m in FAST_MODELS)


def check_model(model: str) -> str:
    """The model name, checked against the models compiled into the core."""
    return as_choice("model", model, available_models())


def t_after(name: str, t_osc):
    """The core's ``t_after`` of a named window: ``t_osc`` past the snap for "through-snap",
    the longest search for the end of the stroke (``T_STOP_EXTRA``) for "first-stroke"."""
    if name == "through-snap":
        return t_osc
    return T_STOP_EXTRA if name == "first-stroke" else 0.0


def core_window(exp) -> tuple[str, float, float]:
    """The core's ``(window, window_start, window_end)`` of ``exp`` (natural time)."""
    window = exp.window_natural
    if isinstance(window, str):
        return window, 0.0, 0.0
    return "interval", float(window[0]), float(window[1])


def f_coefficients(exp) -> tuple[float, float, float]:
    c = exp.coefficients
    return float(c["b1"]), float(c["b2"]), float(c["b3"])


def readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)  # a copy: the arguments are the experiment's own
    a.setflags(write=False)
    return a


def run_core(model: str, y0, params, keywords: dict) -> dict:
    """One run of the compiled core; its ValueError (a bad argument) as ParameterError."""
    try:
        return core().run(model, y0, params, **keywords)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None


# ---------------------------------------------------------------------------- one experiment
class CoreArguments(NamedTuple):
    """The compiled core's arguments for one experiment (natural time), but its start
    (:attr:`Experiment.y0`).

    ``model``; ``params``, the model's parameter vector (read-only); ``keywords`` of
    ``truss._odecore.run``; ``window``, the core's window name (``"interval"`` for a window
    pair); ``t_end``, the end of the search for the snap
    (:func:`~truss.dynamics._protocols.t_stop`, or the end of a window pair).
    """

    model: str
    params: np.ndarray
    keywords: dict
    window: str
    t_end: float


def core_arguments(exp) -> CoreArguments:
    """The compiled core's arguments for ``exp`` (built once per experiment:
    :attr:`Experiment.fast_arguments` caches them, so repeated runs pay only for the
    integration).

    Raises
    ------
    ParameterError
        Without a rate, or for a model not compiled into the core.
    """
    model = check_model(exp.model)
    wname, w0, w1 = core_window(exp)
    rate = exp.rate_natural
    t_end = w1 if wname == "interval" else t_stop(exp.mu0, rate, exp.protocol, exp.t_ramp_natural)
    keywords = core_keywords(
        exp.mu0,
        rate,
        LAWS[exp.protocol],
        exp.t_ramp_natural,
        t_end,
        (wname, t_after(wname, exp.t_osc), w0, w1),
        (exp.rtol, exp.atol),
        f_coefficients(exp),
    )
    return CoreArguments(model, readonly(exp.params(exp.mu0)), keywords, wname, t_end)


def core_keywords(mu0, rate, law, t_ramp, t_end, window, tolerances, fcoef) -> dict:
    """The keywords of ``truss._odecore.run``; ``window`` is ``(name, t_after, start, end)``,
    ``tolerances`` ``(rtol, atol)``, ``fcoef`` ``(b1, b2, b3)``; natural time."""
    name, t_after, w0, w1 = window
    b1, b2, b3 = (float(c) for c in fcoef)
    return dict(
        mu0=float(mu0),
        rate=float(rate),
        law=law,
        t_ramp=float(t_ramp),
        t_end=float(t_end),
        window=name,
        t_after=float(t_after),
        window_start=float(w0),
        window_end=float(w1),
        rtol=float(tolerances[0]),
        atol=float(tolerances[1]),
        max_step=math.inf,
        b1=b1,
        b2=b2,
        b3=b3,
        max_steps=MAX_STEPS,
        record=False,
    )


def integrate_segment(
    model: str, y0, params, *, mu0: float, rate_natural: float, t_end: float, rtol, atol, fcoef
) -> np.ndarray:
    """The state at ``t̂ = t_end`` of the law ``μ = μ0 - r t̂`` from ``y0`` (no snap required).

    Not an experiment: the adiabatic start's descent from a start far above an experiment's μ0
    (:mod:`truss.dynamics._adiabatic`, up to ``μ0 + 32``), with that module's own inputs
    (``params`` in the generated order, ``fcoef = (b1, b2, b3)``, times natural). The compiled
    core checks them (ParameterError).
    """
    window = ("interval", 0.0, 0.0, t_end)
    keywords = core_keywords(mu0, rate_natural, "linear", 0.0, t_end, window, (rtol, atol), fcoef)
    y0 = np.ascontiguousarray(np.asarray(y0, dtype=float))
    params = np.ascontiguousarray(np.asarray(params, dtype=float))
    return np.asarray(run_core(model, y0, params, keywords)["y_final"][0], dtype=float)
