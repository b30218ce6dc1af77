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

The definitions are those of :mod:`truss.dynamics._protocols`. What is run is always a validated
:class:`~truss.dynamics.Experiment` (:func:`run_fast`), or a batch of them
(:func:`run_fast_batch`): the experiment is the one description of an experiment, and its
parameter vector, window and tolerances are validated there. This module converts it to the
core's arguments, once per experiment (:func:`core_arguments`, cached as
:attr:`Experiment.fast_arguments`). The results are in *natural time* ``t̂ = α √(k/m) t``
(times, and rates ``r = |dμ/dt̂|`` per natural time) whatever the experiment's ``time_unit``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace

import numpy as np

from ..validation import ParameterError, as_int_in_range, as_positive
from ._core import (
    FAST_MODELS,
    LAWS,
    MAX_STEPS,
    available_models,
    check_model,
    core,
    core_window,
    f_coefficients,
    run_core,
    t_after,
)
from ._experiment import Experiment
from ._protocols import at_window_end, t_stop

__all__ = [
    "FAST_MODELS",
    "available_models",
    "run_fast",
    "run_fast_batch",
]


def run_fast(experiment: Experiment, *, y0=None, trajectory: bool = False) -> dict:
    """Integrate one experiment on the compiled core.

    A named window requires the snap (RuntimeError without one); a window pair
    ``(start, end)`` ends the integration at its end, snapped or not.

    Parameters
    ----------
    experiment : Experiment
        The experiment (with a rate); its ``method`` and ``integrator`` are not used.
    y0 : array_like, shape (NSTATE,), optional
        A start replacing the experiment's (model coordinates, velocities per natural time), as
        in :func:`truss.dynamics.min_f`.
    trajectory : bool
        Also return the accepted step points up to the end of the run (``t``, ``y``).

    Returns
    -------
    dict
        Natural times throughout: ``snapped`` (bool), ``t_snap``, ``mu_snap``,
        ``max_abs_psi_a``, ``psi_a_at_max`` (signed), ``t_max``, ``f_min``, ``t_fmin``,
        ``psi_s_at_fmin``, ``t_final`` (end of the run: the window's end, the snap when a
        ``μ``-level window closed before it, or the end of an integration without snap),
        ``mu_final``, ``y_final`` (state at ``t_final``), ``nstep``, ``nfev``, ``nreject``,
        ``window`` (the core's name), ``window_start``, ``window_end`` (NaN if the window never
        ended), ``at_window_end`` (the maximum lies on the window's end,
        :func:`~truss.dynamics._protocols.at_window_end`); with ``trajectory``: ``t`` (shape
        ``(m,)``, from 0 to ``t_final``) and ``y`` (``(NSTATE, m)``, model coordinates).
        ``t_snap``/``mu_snap`` are NaN only if ``snapped`` is False.

    Raises
    ------
    ParameterError
        Without a rate, for a model not compiled in, or a bad ``y0``.
    RuntimeError
        Step-size underflow, too many steps, or no snap when one is required.
    """
    return _integrate_fast(experiment, y0=y0, trajectory=trajectory)


def _integrate_fast(
    exp: Experiment, *, y0=None, t_end=None, require_snap=None, trajectory: bool = False
) -> dict:
    """:func:`run_fast` with the controls of a run that are not part of the experiment.

    ``t_end`` (natural time, > 0, not before the end of a window pair) replaces the end of the
    search for the snap (after the snap a named window still runs to its end);
    ``require_snap`` (default: for a named window) raises if ``ψ_S`` never crossed zero upward.
    """
    model, params, keywords, wname, _ = exp.fast_arguments
    y0 = np.ascontiguousarray(exp.y0) if y0 is None else _start_override(model, y0)
    changes = {"record": True} if trajectory else {}
    if t_end is not None:
        t_end = as_positive("t_end (natural time)", t_end)
        if wname == "interval" and keywords["window_end"] > t_end:
            raise ParameterError(
                f"the window end {keywords['window_end']} must be <= t_end = {t_end} (natural time)"
            )
        changes["t_end"] = t_end
    keywords = {**keywords, **changes} if changes else keywords
    out = run_core(model, y0, params, keywords)
    if require_snap is None:
        require_snap = wname != "interval"
    return _finish(out, keywords, trajectory, require_snap)


def _start_override(model: str, y0) -> np.ndarray:
    """A replacement start as a contiguous float array of the model's size, finite."""
    n, _ = core().model_sizes(model)
    y0 = np.ascontiguousarray(np.asarray(y0, dtype=float).reshape(-1))
    if y0.shape != (n,):
        raise ParameterError(f"y0 must have {n} components for model {model!r} (got {y0.size})")
    if not np.all(np.isfinite(y0)):
        raise ParameterError(f"y0 must be finite (got {y0.tolist()})")
    return y0


def _finish(out: dict, keywords: dict, trajectory: bool, require_snap: bool) -> dict:
    """The core's result as documented by :func:`run_fast`."""
    wname = keywords["window"]
    out["y_final"] = out["y_final"][0]
    if trajectory:
        out["t"] = out["t"][0]
        out["y"] = out["y"].T
    out["window"] = wname
    out["window_start"] = keywords["window_start"]
    if wname == "interval":
        out["window_end"] = keywords["window_end"]
    out["at_window_end"] = at_window_end(out["t_max"], out["window_end"])
    if require_snap and not out["snapped"]:
        raise RuntimeError(
            f"no snap-through (upward zero crossing of psi_S) before t_end = "
            f"{keywords['t_end']:.6g} (natural time, mu = {out['mu_final']:.6g}); the "
            "experiment is ill-posed"
        )
    return out


# ---------------------------------------------------------------------------- batches
@dataclass(frozen=True)
class BatchArguments:
    """The compiled batch's arguments for ``n`` cases (natural time; :func:`batch_arguments`).

    Per case: ``y0`` ``(n, NSTATE)``, ``params`` ``(n, NPARAM)``, ``mu0``, ``rate``,
    ``t_ramp``, ``t_end``, ``t_after`` ``(n,)`` and ``fcoef`` ``(n, 3)``; shared: ``model``,
    ``shared`` (the core's keywords ``law``, ``window``, ``window_start``, ``window_end``,
    ``rtol``, ``atol``, ``max_step``, ``max_steps``) and ``experiment``, the first case's
    experiment (for :meth:`tightened`).
    """

    model: str
    y0: np.ndarray
    params: np.ndarray
    mu0: np.ndarray
    rate: np.ndarray
    t_ramp: np.ndarray
    t_end: np.ndarray
    t_after: np.ndarray
    fcoef: np.ndarray
    shared: dict
    experiment: Experiment

    @property
    def n(self) -> int:
        """The number of cases."""
        return self.y0.shape[0]

    def tightened(self) -> BatchArguments:
        """The same cases with the tolerances of :meth:`Experiment.tightened` (the start does
        not depend on the tolerances, so it is not rebuilt)."""
        tight = self.experiment.tightened()
        shared = {**self.shared, "rtol": tight.rtol, "atol": tight.atol}
        return replace(self, shared=shared, experiment=tight)

    def take(self, index) -> BatchArguments:
        """The cases ``index`` (an index array or a slice)."""
        per_case = ("y0", "params", "mu0", "rate", "t_ramp", "t_end", "t_after", "fcoef")
        return replace(self, **{k: np.ascontiguousarray(getattr(self, k)[index]) for k in per_case})


#: Fields the experiments of one batch share (the compiled batch takes them once).
_SHARED_FIELDS = ("model", "protocol", "window_natural", "rtol", "atol")


def _case_column(x, n: int, name: str) -> np.ndarray | None:
    if x is None:
        return None
    a = np.asarray(x, dtype=float)
    try:
        return np.ascontiguousarray(np.broadcast_to(a, (n,)))
    except ValueError:
        raise ParameterError(f"{name} must be a scalar or have one entry per case ({n})") from None


def _batch_cases(experiments, rate, phase) -> tuple[list, np.ndarray | None, np.ndarray | None]:
    """The experiments as one per case, with the rate and phase columns (None: their own)."""
    exps = [experiments] if isinstance(experiments, Experiment) else list(experiments)
    if not exps or not all(isinstance(e, Experiment) for e in exps):
        raise ParameterError("experiments must be an Experiment or a non-empty sequence of them")
    sizes = {len(exps)} | {np.size(x) for x in (rate, phase) if x is not None}
    n = max(sizes)
    if sizes - {1, n}:
        raise ParameterError(
            f"experiments, rate and phase must have one entry per case or one for all (got "
            f"sizes {sorted(sizes)})"
        )
    if n == 0:
        raise ParameterError("a batch needs at least one case")
    if len(exps) == 1:
        exps = exps * n
    rate, phase = _case_column(rate, n, "rate"), _case_column(phase, n, "phase")
    if rate is not None and not np.all(np.isfinite(rate) & (rate > 0)):
        bad = rate[~(np.isfinite(rate) & (rate > 0))][0]
        raise ParameterError(f"rate must be finite numbers > 0 per time_unit (got {bad})")
    return exps, rate, phase


def _groups(exps: list) -> list[tuple[Experiment, np.ndarray]]:
    """The distinct experiment objects of the cases and the cases of each."""
    groups: dict[int, tuple[Experiment, list]] = {}
    for i, e in enumerate(exps):
        groups.setdefault(id(e), (e, []))[1].append(i)
    first = exps[0]
    for e, _ in groups.values():
        for name in _SHARED_FIELDS:
            if getattr(e, name) != getattr(first, name):
                raise ParameterError(
                    f"the experiments of a batch must share their {name} (got "
                    f"{getattr(first, name)!r} and {getattr(e, name)!r})"
                )
    return [(e, np.asarray(idx)) for e, idx in groups.values()]


def batch_arguments(experiments, *, rate=None, phase=None) -> BatchArguments:
    """The compiled batch's arguments for the cases of :func:`run_fast_batch` (same
    parameters), built from each distinct experiment once."""
    exps, rate, phase = _batch_cases(experiments, rate, phase)
    first, n = exps[0], len(exps)
    model = check_model(first.model)
    ns, npar = core().model_sizes(model)
    y0, params, fcoef = np.empty((n, ns)), np.empty((n, npar)), np.empty((n, 3))
    cols = {k: np.empty(n) for k in ("mu0", "rate", "t_ramp", "t_osc")}
    for e, idx in _groups(exps):
        r = e.rate_natural if rate is None else rate[idx] / e.unit_scale
        cols["rate"][idx] = r
        y0[idx] = e.initial_states(cols["rate"][idx], None if phase is None else phase[idx])
        params[idx] = e.params(e.mu0)
        fcoef[idx] = f_coefficients(e)
        cols["mu0"][idx] = e.mu0
        cols["t_ramp"][idx] = e.t_ramp_natural
        cols["t_osc"][idx] = e.t_osc
    wname, w0, w1 = core_window(first)
    if wname == "interval":
        t_end = np.full(n, w1)
    else:
        t_end = t_stop(cols["mu0"], cols["rate"], first.protocol, cols["t_ramp"])
    shared = dict(
        law=LAWS[first.protocol],
        window=wname,
        window_start=w0,
        window_end=w1,
        rtol=first.rtol,
        atol=first.atol,
        max_step=math.inf,
        max_steps=MAX_STEPS,
    )
    after = np.ascontiguousarray(np.broadcast_to(t_after(wname, cols["t_osc"]), (n,)))
    return BatchArguments(
        model, y0, params, cols["mu0"], cols["rate"], cols["t_ramp"], t_end, after, fcoef,
        shared, first,
    )  # fmt: skip


def run_fast_batch(
    experiments, *, rate=None, phase=None, n_threads: int | None = None, require_snap=None
) -> dict:
    """Integrate many experiments on the compiled core, on several threads.

    Each case is integrated exactly as by :func:`run_fast` (same steps, bit-identical results,
    whatever the number of threads); the GIL is released while the C++ threads run.

    Parameters
    ----------
    experiments : Experiment or sequence of Experiment
        One experiment for all cases, or one per case. They share the model, the protocol,
        the window (in natural time) and the tolerances (the compiled batch takes them once);
        the truss, the start, the imperfection and the precursor may differ. The start of each
        case is built from its experiment (vectorised over the cases of one experiment object).
    rate : float or array_like, optional
        The cases' rates ``|dμ/dt| > 0`` per their experiment's ``time_unit``: case ``i`` is
        ``experiments[i].replace(rate=rate[i])``, without building that experiment. Default:
        the experiments' own rates.
    phase : float or array_like, optional
        The cases' precursor phases (radians), likewise.
    n_threads : int, optional
        Threads (default ``os.cpu_count()``).
    require_snap : bool, optional
        Raise if a case did not snap (default: for a named window, as :func:`run_fast`); with
        False such a case has ``snapped=False`` and NaN snap data.

    Returns
    -------
    dict of ndarray
        The keys of :func:`run_fast` (except ``window`` and ``window_start``) as arrays of shape
        ``(n,)`` (``y_final``: ``(n, NSTATE)``; ``snapped``, ``at_window_end``: bool; counts:
        int64), in natural time.

    Raises
    ------
    ParameterError
        For experiments that do not share the batch's settings, a rate without an experiment
        rate, columns of the wrong size, or a bad argument of the core.
    RuntimeError
        A failed integration, or no snap when one is required (the message names the case).
    """
    args = batch_arguments(experiments, rate=rate, phase=phase)
    return run_batch(args, n_threads=n_threads, require_snap=require_snap)


def run_batch(args: BatchArguments, *, n_threads: int | None = None, require_snap=None) -> dict:
    """The compiled batch on prepared arguments (:func:`batch_arguments`); the result of
    :func:`run_fast_batch`."""
    if n_threads is None:
        n_threads = os.cpu_count() or 1
    n_threads = as_int_in_range("n_threads", n_threads, 1, 1024)
    compiled, a = core(), args
    try:
        table = compiled.run_batch(
            a.model, a.y0, a.params, a.mu0, a.rate, a.t_ramp, a.t_end, a.t_after, a.fcoef,
            n_threads=n_threads, **a.shared,
        )  # fmt: skip
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    fields = compiled.result_fields()
    out = {name: table[:, k] for k, name in enumerate(fields)}
    out["snapped"] = out["snapped"] != 0.0
    for key in ("nstep", "nfev", "nreject"):
        out[key] = out[key].astype(np.int64)
    out["y_final"] = table[:, len(fields) :]
    if a.shared["window"] == "interval":
        out["window_end"] = np.full(a.n, a.shared["window_end"])
    out["at_window_end"] = at_window_end(out["t_max"], out["window_end"])
    if require_snap is None:
        require_snap = a.shared["window"] != "interval"
    if require_snap and not np.all(out["snapped"]):
        i = int(np.argmin(out["snapped"]))
        raise RuntimeError(
            f"case {i}: no snap-through before t_end = {a.t_end[i]:.6g} (natural time, "
            f"mu = {out['mu_final'][i]:.6g}); the experiment is ill-posed"
        )
    return out
