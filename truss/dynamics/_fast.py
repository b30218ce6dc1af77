"""The compiled fast path: whole unloading experiments integrated in C++ (``truss._odecore``).

The C++ module runs DOP853 (SciPy's coefficients, error norm and step-size control, so it takes
the same steps as ``solve_ivp(method="DOP853")``) on the generated right-hand side of the model
(``cpp/generated/<model>.h``, from the same symbolic equations as ``truss._generated``), with
``μ(t̂)`` of the protocol, and locates on the 7th-order dense output

* the snap instant ``t_snap`` (first upward zero crossing of ``ψ_S``),
* the end of a window defined by the trajectory (the first root of ``dψ_S/dt̂`` after the snap
  for ``"first-stroke"``, the root of ``μ(t̂) = μ_end`` for ``"unstable-region"`` and
  ``"to-zero"``),
* ``max|ψ_A|`` over the window (end points and roots of ``dψ_A/dt̂ = 0``),
* the minimum of ``f = b1 - b2 μ + b3 ψ_S²`` over the same window (end points and roots of
  ``df/dt̂ = 0``), used for the critical rate.

The definitions are those of :mod:`truss.dynamics._protocols`. Everything here is in *natural
time* ``t̂ = α √(k/m) t``: rates are ``r = |dμ/dt̂|`` per natural time, times are natural times.
Unit conversion and initial states are the job of the caller (:func:`truss.dynamics.simulate`,
:mod:`truss.sweeps`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping

import numpy as np

from .. import statics
from .._compiled import odecore
from ..constants import T_OSC
from ..validation import ParameterError, as_choice, as_in_range, as_int_in_range, as_positive
from ._protocols import (
    DEFAULT_WINDOW,
    MU_STOP,
    PROTOCOLS,
    T_STOP_EXTRA,
    WINDOWS,
    at_window_end,
    t_stop,
)

__all__ = [
    "FAST_MODELS",
    "integrate_fast",
    "integrate_fast_batch",
    "available_models",
    "run_fast",
]

#: Models of the fast path (their generated headers are always compiled in).
FAST_MODELS: tuple[str, ...] = ("linear", "quartic", "exact")

_LAW = {"rest": "linear", "slow-manifold": "linear", "adiabatic": "linear", "ramp": "ramp"}


def _core():
    """The compiled core (method='reference' does not need it)."""
    return odecore()


def available_models() -> tuple[str, ...]:
    """Models compiled into ``truss._odecore`` (a subset of :data:`FAST_MODELS`)."""
    return tuple(m for m in _core().models() if m in FAST_MODELS)


def _model_params(model: str) -> tuple[str, ...]:
    return tuple(statics.load(model).PARAMS)


def _fcoef(beta: float, l0c: float) -> tuple[float, float, float]:
    c = statics.coefficients(beta, l0c)
    return c["b1"], c["b2"], c["b3"]


def _check_model(model: str) -> str:
    """The model name, checked against the models compiled into the core (the three generated
    models are always compiled in; ``test-*`` models exist for the core's own tests)."""
    names = _core().models()
    allowed = tuple(m for m in names if m in FAST_MODELS or m.startswith("test-"))
    return as_choice("model", model, allowed)


def _param_vector(model: str, params) -> np.ndarray:
    """Model parameters in the generated order; ``mu`` (index 0) is overwritten by ``μ(t̂)``."""
    if isinstance(params, Mapping):
        names = _model_params(model)
        unknown = set(params) - set(names)
        if unknown:
            raise ParameterError(f"unknown parameter(s) {sorted(unknown)} for model {model!r}")
        missing = [n for n in names[1:] if n not in params]
        if missing:
            raise ParameterError(f"missing parameter(s) {missing} for model {model!r}")
        return np.array([float(params.get(n, 0.0)) for n in names], dtype=float)
    return np.ascontiguousarray(np.asarray(params, dtype=float))


def _beta_l0c(model: str, p: np.ndarray):
    names = _model_params(model)
    return p[..., names.index("beta")], p[..., names.index("l0c")]


def _t_after(name: str, t_osc):
    """The core's ``t_after`` of a named window: ``t_osc`` past the snap for "through-snap",
    the longest search for the end of the stroke (``T_STOP_EXTRA``) for "first-stroke"."""
    if name == "through-snap":
        return t_osc
    return T_STOP_EXTRA if name == "first-stroke" else 0.0


def _window(window, t_osc):
    """(name, t_after, start, end) for the C++ core; times in natural units."""
    if isinstance(window, str):
        name = as_choice("window", window, WINDOWS)
        if name == "through-snap":
            t_osc = as_positive("t_osc (natural time units)", t_osc)
        return name, _t_after(name, t_osc), 0.0, 0.0
    try:
        w0, w1 = (float(w) for w in window)
    except (TypeError, ValueError):
        raise ParameterError(
            f"window must be one of {WINDOWS} or a pair (start, end) in natural time "
            f"(got {window!r})"
        ) from None
    if not (math.isfinite(w0) and math.isfinite(w1) and 0.0 <= w0 < w1):
        raise ParameterError(
            f"window must satisfy 0 <= start < end (natural time) (got start={w0}, end={w1})"
        )
    return "interval", 0.0, w0, w1


def _tolerances(rtol, atol):
    rtol = as_in_range("rtol", rtol, 1e-15, 1.0, hi_open=True)
    atol = as_positive("atol", atol)
    return rtol, atol


def integrate_fast(
    model: str,
    y0,
    params,
    *,
    mu0: float,
    rate_natural: float,
    protocol: str = "rest",
    t_ramp: float = 0.0,
    t_end: float | None = None,
    window=DEFAULT_WINDOW,
    t_osc: float = T_OSC,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    fcoef: tuple[float, float, float] | None = None,
    max_step: float = math.inf,
    max_steps: int = 1_000_000,
    require_snap: bool = True,
    trajectory: bool = True,
) -> dict:
    """Integrate one unloading experiment in compiled code.

    Parameters
    ----------
    model : {"linear", "quartic", "exact"}
        Model level (the compiled-in generated right-hand side).
    y0 : array_like, shape (NSTATE,)
        State at ``t̂ = 0`` in the model's coordinates (velocities per natural time), e.g. from
        :func:`truss.dynamics.initial_state`.
    params : sequence or mapping
        Model parameters in the order of the generated module's ``PARAMS`` (or by name); the
        value of ``mu`` is ignored (it is ``μ(t̂)`` of the protocol).
    mu0 : float
        ``μ(0)`` (dimensionless).
    rate_natural : float
        Unloading rate ``r = |dμ/dt̂| > 0`` **per natural time** (a paper rate ``|μ̇|`` per
        ``t_osc`` is ``r = |μ̇| / t_osc``).
    protocol : {"rest", "slow-manifold", "adiabatic", "ramp"}
        Start protocol; it fixes ``μ(t̂)`` (the initial state is the caller's).
    t_ramp : float
        Ramp duration ``T`` in natural time (``"ramp"`` only, > 0).
    t_end : float, optional
        End of the search for the snap, in natural time; default
        :func:`truss.dynamics._protocols.t_stop`. After the snap the integration runs to the
        end of a named window, even beyond ``t_end`` (as the reference path does). For an
        interval window the default is its end.
    window : str or (float, float)
        Window of ``max|ψ_A|`` and ``min f``: a named window of ``_protocols`` (default
        ``DEFAULT_WINDOW``) or an interval ``(start, end)`` in natural time. The windows ending
        at ``μ = b1/b2`` or ``μ = 0`` use ``fcoef``'s ``b1``, ``b2``.
    t_osc : float
        The extension of ``"through-snap"`` past ``t_snap``, in natural time (default 9.477).
    rtol, atol : float
        Tolerances of DOP853, with SciPy's meaning (``rtol`` in [1e-15, 1)).
    fcoef : (b1, b2, b3), optional
        Coefficients of ``f = b1 - b2 μ + b3 ψ_S²``; default: the generated coefficients at the
        model's ``beta`` and ``l0c``.
    max_step : float
        Largest step (natural time).
    max_steps : int
        Steps after which the integration fails (RuntimeError).
    require_snap : bool
        Raise if ``ψ_S`` never crossed zero upward before the end (default True, as the
        reference path); with False such a run returns ``snapped=False`` and NaN snap data.
    trajectory : bool
        Also return the accepted step points up to the end of the run (``t``, ``y``).

    Returns
    -------
    dict
        ``snapped`` (bool), ``t_snap``, ``mu_snap``, ``max_abs_psi_a``, ``psi_a_at_max``
        (signed), ``t_max``, ``f_min``, ``t_fmin``, ``psi_s_at_fmin``, ``t_final`` (end of the
        run: the window's end, the snap when a ``μ``-level window closed before it, or the end
        of an integration without snap), ``mu_final``, ``y_final`` (state at ``t_final``),
        ``nstep``, ``nfev``, ``nreject``, ``window`` (name), ``window_start``,
        ``window_end`` (NaN if the window never ended), ``at_window_end`` (the maximum lies on
        the window's end, :func:`~truss.dynamics._protocols.at_window_end`); with
        ``trajectory``: ``t`` (shape ``(m,)``, the accepted step points from 0 to ``t_final``,
        which is the last point) and ``y`` (``(NSTATE, m)``, model coordinates). Times are
        natural times; ``t_snap``/``mu_snap`` are NaN only if ``snapped`` is False.

    Raises
    ------
    ParameterError
        Bad input (non-positive rate or ``t_end``, tolerances out of range, non-finite state,
        unknown model/protocol/window).
    RuntimeError
        Step-size underflow, too many steps, or no snap when one is required.
    """
    model, y0, p, kw, wname, t_end = core_arguments(
        model,
        y0,
        params,
        mu0=mu0,
        rate_natural=rate_natural,
        protocol=protocol,
        t_ramp=t_ramp,
        t_end=t_end,
        window=window,
        t_osc=t_osc,
        rtol=rtol,
        atol=atol,
        fcoef=fcoef,
        max_step=max_step,
        max_steps=max_steps,
        trajectory=trajectory,
    )
    try:
        out = _core().run(model, y0, p, **kw)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    return _finish(
        out, wname, kw["window_start"], kw["window_end"], trajectory, require_snap, t_end
    )


def core_arguments(
    model,
    y0,
    params,
    *,
    mu0,
    rate_natural,
    protocol,
    t_ramp,
    t_end,
    window,
    t_osc,
    rtol,
    atol,
    fcoef=None,
    max_step=math.inf,
    max_steps=1_000_000,
    trajectory=False,
) -> tuple:
    """Validate the arguments of :func:`integrate_fast` into the compiled core's:
    ``(model, y0, params, keywords, window_name, t_end)`` (``y0`` and ``params`` contiguous
    float arrays)."""
    model = _check_model(model)
    protocol = as_choice("protocol", protocol, PROTOCOLS)
    rate_natural = as_positive("rate_natural (per natural time)", rate_natural)
    if protocol == "ramp":
        t_ramp = as_positive("t_ramp (natural time)", t_ramp)
    rtol, atol = _tolerances(rtol, atol)
    wname, t_after, w0, w1 = _window(window, t_osc)
    t_end = _t_end(t_end, float(mu0), rate_natural, protocol, t_ramp, wname, w1)
    max_steps = as_int_in_range("max_steps", max_steps, 1, None)
    y0, p = _state_and_params(model, y0, params)
    if fcoef is None:
        fcoef = _fcoef(*map(float, _beta_l0c(model, p)))
    b1, b2, b3 = (float(c) for c in fcoef)
    kw = dict(
        mu0=float(mu0),
        rate=rate_natural,
        law=_LAW[protocol],
        t_ramp=float(t_ramp),
        t_end=float(t_end),
        window=wname,
        t_after=t_after,
        window_start=w0,
        window_end=w1,
        rtol=rtol,
        atol=atol,
        max_step=float(max_step),
        b1=b1,
        b2=b2,
        b3=b3,
        max_steps=max_steps,
        record=bool(trajectory),
    )
    return model, y0, p, kw, wname, t_end


def _t_end(t_end, mu0, rate_natural, protocol, t_ramp, wname, w1) -> float:
    """The end of the search for the snap (natural time), checked against the window."""
    if t_end is None:
        t_end = w1 if wname == "interval" else t_stop(mu0, rate_natural, protocol, t_ramp)
    t_end = as_positive("t_end (natural time)", t_end)
    if wname == "interval" and w1 > t_end:
        raise ParameterError(f"the window end {w1} must be <= t_end = {t_end} (natural time)")
    return t_end


def _state_and_params(model: str, y0, params):
    """``y0`` and the parameter vector as contiguous float arrays of the model's sizes."""
    n, npar = _core().model_sizes(model)
    y0 = np.ascontiguousarray(np.asarray(y0, dtype=float).reshape(-1))
    if y0.shape != (n,):
        raise ParameterError(f"y0 must have {n} components for model {model!r} (got {y0.size})")
    if not np.all(np.isfinite(y0)):
        raise ParameterError(f"y0 must be finite (got {y0.tolist()})")
    p = _param_vector(model, params)
    if p.shape != (npar,):
        raise ParameterError(f"params must have {npar} entries for model {model!r} (got {p.size})")
    return y0, p


def _finish(out: dict, wname, w0, w1, trajectory, require_snap, t_end) -> dict:
    """The core's result as documented by :func:`integrate_fast`."""
    out["y_final"] = out["y_final"][0]
    if trajectory:
        out["t"] = out["t"][0]
        out["y"] = out["y"].T
    out["window"] = wname
    out["window_start"] = w0
    if wname == "interval":
        out["window_end"] = w1
    out["at_window_end"] = at_window_end(out["t_max"], out["window_end"])
    if require_snap and not out["snapped"]:
        raise RuntimeError(
            f"no snap-through (upward zero crossing of psi_S) before t_end = {t_end:.6g} "
            f"(natural time, mu = {out['mu_final']:.6g}); the experiment is ill-posed"
        )
    return out


def fast_arguments(exp) -> tuple:
    """The validated arguments of the compiled core for :class:`~truss.dynamics.Experiment`
    ``exp`` (:func:`core_arguments`; a named window's search for the snap ends at
    :func:`~truss.dynamics._protocols.t_stop`, an interval window at its end).

    Computed once per experiment (:attr:`Experiment.fast_arguments` caches it), so repeated
    runs of one experiment pay only for the integration.
    """
    window = exp.window_natural
    custom = isinstance(window, tuple)
    c = exp.coefficients
    model, y0, p, kw, wname, t_end = core_arguments(
        exp.model,
        exp.y0,
        exp.params(exp.mu0),
        mu0=exp.mu0,
        rate_natural=exp.rate_natural,
        protocol=exp.protocol,
        t_ramp=exp.t_ramp_natural,
        t_end=window[1]
        if custom
        else t_stop(exp.mu0, exp.rate_natural, exp.protocol, exp.t_ramp_natural),
        window=window,
        t_osc=exp.t_osc,
        rtol=exp.rtol,
        atol=exp.atol,
        fcoef=(c["b1"], c["b2"], c["b3"]),
    )
    y0, p = y0.copy(), p.copy()  # the cached arguments are the experiment's own, read-only
    y0.setflags(write=False)
    p.setflags(write=False)
    return model, y0, p, kw, wname, t_end


def run_fast(exp) -> dict:
    """One :class:`~truss.dynamics.Experiment` on the compiled core (:func:`integrate_fast`,
    without the trajectory).

    A named window requires the snap; a window pair ``(start, end)`` ends the integration at
    its end, snapped or not. The core's arguments are validated once per experiment
    (:func:`fast_arguments`).
    """
    model, y0, p, kw, wname, t_end = exp.fast_arguments
    try:
        out = _core().run(model, y0, p, **kw)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    custom = wname == "interval"
    return _finish(out, wname, kw["window_start"], kw["window_end"], False, not custom, t_end)


def _column(x, n: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    try:
        a = np.broadcast_to(a, (n,))
    except ValueError:
        raise ParameterError(f"{name} must be a scalar or have one entry per case ({n})") from None
    return np.ascontiguousarray(a)


def integrate_fast_batch(
    model: str,
    y0,
    params,
    *,
    mu0,
    rate_natural,
    protocol: str = "rest",
    t_ramp=0.0,
    t_end=None,
    window=DEFAULT_WINDOW,
    t_osc=T_OSC,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    fcoef=None,
    max_step: float = math.inf,
    max_steps: int = 1_000_000,
    n_threads: int | None = None,
    require_snap: bool = True,
) -> dict:
    """Integrate many unloading experiments in compiled code on several threads.

    Parameters are those of :func:`integrate_fast`, vectorised over cases: ``y0`` has shape
    ``(n, NSTATE)``; ``params`` ``(n, NPARAM)`` or ``(NPARAM,)``; ``mu0``, ``rate_natural``
    (per natural time), ``t_ramp``, ``t_end``, ``t_osc`` (natural time) are scalars or have
    shape ``(n,)``; ``fcoef`` is ``(3,)`` or ``(n, 3)``. ``protocol``, ``window`` and the
    tolerances are shared. ``n_threads`` defaults to ``os.cpu_count()``; the GIL is released
    while the C++ threads run. Each case is integrated exactly as by :func:`integrate_fast`
    (same steps, bit-identical results, whatever the number of threads).

    Returns
    -------
    dict of ndarray
        The keys of :func:`integrate_fast` (except ``window`` and ``window_start``) as arrays
        of shape ``(n,)`` (``y_final``: ``(n, NSTATE)``; ``snapped``, ``at_window_end``: bool;
        counts: int64).
    """
    model = _check_model(model)
    protocol = as_choice("protocol", protocol, PROTOCOLS)
    rtol, atol = _tolerances(rtol, atol)
    core = _core()
    ns, npar = core.model_sizes(model)
    y0 = np.ascontiguousarray(np.asarray(y0, dtype=float))
    if y0.ndim != 2 or y0.shape[1] != ns:
        raise ParameterError(f"y0 must have shape (n, {ns}) for model {model!r} (got {y0.shape})")
    n = y0.shape[0]
    if n == 0:
        raise ParameterError("y0 must hold at least one case (got shape (0, NSTATE))")
    if isinstance(params, Mapping):
        params = _param_vector(model, params)
    p = np.asarray(params, dtype=float)
    try:
        p = np.ascontiguousarray(np.broadcast_to(p, (n, npar)))
    except ValueError:
        raise ParameterError(
            f"params must have shape ({npar},) or ({n}, {npar}) (got {p.shape})"
        ) from None
    mu0 = _column(mu0, n, "mu0")
    rate = _column(rate_natural, n, "rate_natural")
    if not np.all(rate > 0) or not np.all(np.isfinite(rate)):
        bad = rate[~((rate > 0) & np.isfinite(rate))][0]
        raise ParameterError(f"rate_natural must be a finite number > 0 (got {bad})")
    ramp = _column(t_ramp, n, "t_ramp")
    if isinstance(window, str):
        wname = as_choice("window", window, WINDOWS)
        w0 = w1 = 0.0
    else:
        wname, _, w0, w1 = _window(window, 1.0)
    if t_end is None:
        # t_stop of _protocols, vectorised
        t_end = (mu0 - MU_STOP) / rate + T_STOP_EXTRA + (0.5 * ramp if protocol == "ramp" else 0.0)
        if wname == "interval":
            t_end = np.full(n, w1)
    t_end = _column(t_end, n, "t_end")
    after = _column(_t_after(wname, t_osc), n, "t_osc")
    if fcoef is None:
        beta, l0c = _beta_l0c(model, p)
        pairs = np.stack([beta, l0c], axis=-1)
        uniq, inv = np.unique(pairs, axis=0, return_inverse=True)
        table = np.array([_fcoef(float(b), float(c)) for b, c in uniq])
        fc = np.ascontiguousarray(table[np.asarray(inv).reshape(-1)])
    else:
        fc = np.ascontiguousarray(np.broadcast_to(np.asarray(fcoef, dtype=float), (n, 3)))
    if n_threads is None:
        n_threads = os.cpu_count() or 1
    n_threads = as_int_in_range("n_threads", n_threads, 1, 1024)
    max_steps = as_int_in_range("max_steps", max_steps, 1, None)
    try:
        table = core.run_batch(
            model,
            y0,
            p,
            mu0,
            rate,
            ramp,
            t_end,
            after,
            fc,
            law=_LAW[protocol],
            window=wname,
            window_start=w0,
            window_end=w1,
            rtol=rtol,
            atol=atol,
            max_step=float(max_step),
            max_steps=max_steps,
            n_threads=n_threads,
        )
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    fields = core.result_fields()
    out = {name: table[:, k] for k, name in enumerate(fields)}
    out["snapped"] = out["snapped"] != 0.0
    for key in ("nstep", "nfev", "nreject"):
        out[key] = out[key].astype(np.int64)
    out["y_final"] = table[:, len(fields) :]
    if wname == "interval":
        out["window_end"] = np.full(n, w1)
    out["at_window_end"] = at_window_end(out["t_max"], out["window_end"])
    if require_snap and not np.all(out["snapped"]):
        i = int(np.argmin(out["snapped"]))
        raise RuntimeError(
            f"case {i}: no snap-through before t_end = {t_end[i]:.6g} (natural time, "
            f"mu = {out['mu_final'][i]:.6g}); the experiment is ill-posed"
        )
    return out
