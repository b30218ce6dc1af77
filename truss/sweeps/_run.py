"""Parameter sweeps of unloading experiments -> labelled ``xarray.Dataset``.

A sweep is the full grid ``rate × δα̂ × amplitude × phase`` (the amplitude axis is either
``γ = ψ_A⁰/δα̂``, the paper's choice, or ``ψ_A⁰`` itself). Every grid point is one experiment of
:func:`truss.dynamics.simulate` (same protocol definitions, same initial state from
:func:`truss.dynamics.initial_state`). The compiled path runs all of them in C++ threads; the
reference path (SciPy ``solve_ivp``) runs them in a process pool.
"""

from __future__ import annotations

import datetime as _dt
import os

import numpy as np

from ..dynamics import Experiment, as_experiment, integrate_fast_batch, simulate
from ..validation import ParameterError, as_int_in_range
from ._grid import as_axis

__all__ = ["sweep", "METHODS", "SWEEP_DEFAULTS"]

METHODS: tuple[str, ...] = ("fast", "reference")


def _progress(total, enabled, desc):
    from tqdm.auto import tqdm

    return tqdm(total=total, disable=not enabled, desc=desc, unit="run", leave=False)


#: Values of every case whose integration error is estimated (``<name>_error`` variables).
_ERROR_VALUES = ("max_abs_psi_a", "t_snap", "mu_snap", "t_max")


def _reference_case(exp) -> dict:
    """One reference-path experiment (top level so a process pool can pickle it); times in
    natural time."""
    r = simulate(exp)
    s = exp.unit_scale
    out = {
        "max_abs_psi_a": r.max_abs_psi_a,
        "t_snap": r.t_snap_natural,
        "mu_snap": r.mu_snap,
        "t_max": r.t_max * s,  # simulate returns time_unit; stored natural here
        "window_end": r.window[1] * s,
        "at_window_end": r.at_window_end,
    }
    if r.errors is not None:
        for key in _ERROR_VALUES:
            err = r.errors[key]
            out[f"{key}_error"] = err * s if key in ("t_snap", "t_max") else err
    return out


#: Defaults of a keyword call of :func:`sweep` where they differ from :class:`Experiment`'s.
SWEEP_DEFAULTS = {"method": "fast"}


def sweep(
    experiment=None,
    /,
    *,
    rate=None,
    phase=None,
    dalpha=None,
    gamma=None,
    psi_a0=None,
    n_workers: int | None = None,
    progress: bool = True,
    chunk: int = 2048,
    **kwargs,
):
    """Run a grid of unloading experiments.

    Parameters
    ----------
    experiment : Experiment, float or sequence of float
        The base experiment of every grid point (its fields that are not swept are shared), or
        the rate axis with the other fields as keywords (``sweep([0.05, 0.1], dalpha=1e-3)``;
        then ``method`` defaults to ``"fast"`` and ``dalpha`` to ``1e-3``).
    rate : float or sequence of float, optional
        Unloading rates ``|dμ/dt|`` (> 0) per ``time_unit``: per ``t_osc`` (the paper's
        ``|μ̇|``, default) or per natural time ``t̂ = α √(k/m) t``. Default: the experiment's.
    phase : float or sequence of float, optional
        Precursor phases ``φ`` in radians (see :mod:`truss.dynamics._protocols`); use
        :func:`truss.sweeps.phase_grid` for an equispaced grid on ``[0, 2π)``. Default: the
        experiment's.
    dalpha : float or sequence of float, optional
        Imperfections ``δα̂ = δα/α`` (dimensionless). Default: the experiment's.
    gamma : float or sequence of float, optional
        ``γ = ψ_A⁰/δα̂ >= 0`` (the paper's ratio): ``ψ_A⁰ = γ |δα̂|``.
    psi_a0 : float or sequence of float, optional
        Precursor amplitudes ``ψ_A⁰ >= 0`` instead of ``gamma`` (exclusive with it). With
        neither, the amplitude axis is ``γ = 0`` for a keyword call and the experiment's
        ``ψ_A⁰`` for an experiment.
    n_workers : int, optional
        Threads (``method="fast"``: compiled C++) or processes (``"reference"``: SciPy
        ``solve_ivp``); default ``os.cpu_count()``.
    progress : bool
        Show a tqdm progress bar.
    chunk : int
        Cases per compiled batch call (granularity of the progress bar).
    **kwargs
        Fields of :class:`~truss.dynamics.Experiment` (``mu0``, ``protocol``, ``model``,
        ``beta``, ``l0c``, ``alpha``, ``t_osc``, ``time_unit``, ``window``, ``t_ramp``,
        ``rtol``, ``atol``, ``method``), or changes to the given experiment.

    Returns
    -------
    xarray.Dataset
        Dimensions ``(rate, dalpha, gamma | psi_a0, phase)``. Variables: ``max_abs_psi_a``,
        ``t_snap``, ``mu_snap``, ``t_max``, ``window_end`` (times in ``time_unit``),
        ``at_window_end`` (bool: the maximum lies on the window's end), ``growth``
        (``max|ψ_A|/δα̂``, when no ``δα̂`` is 0), ``amplification`` (``max|ψ_A|/ψ_A⁰``, when no
        ``ψ_A⁰`` is 0); with the experiment's ``error_estimate`` (default) the estimated
        integration error ``<name>_error`` of each of these values (from a second run of every
        case at hundredfold tighter tolerances, see :class:`~truss.dynamics.SimulationResult`);
        the fast path adds ``psi_a_at_max`` (signed), ``f_min``, ``t_fmin`` (minimum of
        ``f = b1 - b2 μ + b3 ψ_S²`` over the window), ``nstep``, ``nfev``. Coordinates carry
        units in ``attrs["units"]``; the dataset's attrs record every setting.
    """
    base, axes = _base_and_axes(experiment, rate, phase, dalpha, gamma, psi_a0, kwargs)
    if n_workers is None:
        n_workers = os.cpu_count() or 1
    n_workers = as_int_in_range("n_workers", n_workers, 1, 1024)
    chunk = as_int_in_range("chunk", chunk, 1, 10_000_000)
    grid = _Grid(base, *axes)
    if base.method == "fast":
        data = _run_fast(grid, n_workers, progress, chunk)
    else:
        data = _run_reference(grid, n_workers, progress)
    return _dataset(grid, data)


def _base_and_axes(experiment, rate, phase, dalpha, gamma, psi_a0, kwargs):
    """The base experiment and the four validated axes of a :func:`sweep` call."""
    keyword_call = not isinstance(experiment, Experiment)
    if keyword_call:
        if experiment is not None and rate is not None:
            raise ParameterError("rate given twice (positionally and as rate=)")
        rate = experiment if experiment is not None else rate
        dalpha = 1e-3 if dalpha is None else dalpha
        base = as_experiment(None, {**kwargs, "rate": None}, SWEEP_DEFAULTS)
    else:
        base = as_experiment(experiment, kwargs)
        rate = base.rate if rate is None else rate
        dalpha = base.dalpha if dalpha is None else dalpha
        if gamma is None and psi_a0 is None:
            psi_a0 = base.psi_a0
    if rate is None:
        raise ParameterError("rate is required (finite numbers > 0 per time_unit)")
    tu_name = "t_osc" if base.time_unit == "t_osc" else "natural time"
    rates = as_axis(f"rate (per {tu_name})", rate, positive=True)
    phases = as_axis("phase (radians)", base.phase if phase is None else phase)
    dalphas = as_axis("dalpha", dalpha)
    if gamma is not None and psi_a0 is not None:
        raise ParameterError("give either gamma (= psi_a0/dalpha) or psi_a0, not both")
    if psi_a0 is not None:
        amps = as_axis("psi_a0", psi_a0, nonnegative=True)
        return base, (rates, phases, dalphas, "psi_a0", amps)
    amps = as_axis("gamma", 0.0 if gamma is None else gamma, nonnegative=True)
    if np.any(dalphas == 0) and np.any(amps > 0):
        raise ParameterError(
            "gamma = psi_a0/dalpha is undefined for dalpha = 0; sweep psi_a0 instead"
        )
    return base, (rates, phases, dalphas, "gamma", amps)


class _Grid:
    """The grid ``rate × δα̂ × amplitude × phase`` of a sweep, with one validated experiment per
    ``(δα̂, amplitude)`` (the rate and phase enter only the initial state)."""

    def __init__(self, base, rates, phases, dalphas, amp_name, amps):
        self.base, self.rates, self.phases, self.dalphas = base, rates, phases, dalphas
        self.amp_name, self.amps = amp_name, amps
        if amp_name == "psi_a0":
            self.amp_table = np.broadcast_to(amps[None, :], (dalphas.size, amps.size))
        else:
            self.amp_table = np.abs(dalphas)[:, None] * amps[None, :]  # ψ_A⁰ of (δα̂, γ)
        self.exps = {
            (j, k): base.replace(
                rate=float(rates[0]), dalpha=float(d), psi_a0=float(self.amp_table[j, k]), phase=0.0
            )
            for j, d in enumerate(dalphas)
            for k in range(amps.size)
        }
        self.scale = base.unit_scale  # natural time per time unit
        self.rates_nat = rates / self.scale
        self.shape = (rates.size, dalphas.size, amps.size, phases.size)
        self.n = int(np.prod(self.shape))


_TIME_KEYS = ("t_snap", "t_max", "t_fmin", "window_end", "t_snap_error", "t_max_error")


def _dataset(grid: _Grid, data: dict):
    """The labelled dataset of a finished sweep (times converted to ``time_unit``)."""
    import xarray as xr

    base = grid.base
    tu = "t_osc" if base.time_unit == "t_osc" else "natural time"
    dims = ("rate", "dalpha", grid.amp_name, "phase")
    attrs = _variable_attrs(tu)
    data_vars = {}
    for key, arr in data.items():
        vals = arr.reshape(grid.shape)
        data_vars[key] = (dims, vals / grid.scale if key in _TIME_KEYS else vals, attrs[key])
    vmax = data["max_abs_psi_a"].reshape(grid.shape)
    err = data.get("max_abs_psi_a_error")
    err = None if err is None else err.reshape(grid.shape)
    if np.all(grid.dalphas != 0):
        d = grid.dalphas[None, :, None, None]
        g = vmax / d
        data_vars["growth"] = (dims, g, {"units": "1", "long_name": "growth G = max|psi_A|/dalpha"})
        if err is not None:
            data_vars["growth_error"] = (dims, err / np.abs(d), _error_attrs("growth G", "1"))
    if np.all(grid.amp_table > 0):
        amp = np.asarray(grid.amp_table)[None, :, :, None]
        a = vmax / amp
        data_vars["amplification"] = (
            dims,
            a,
            {"units": "1", "long_name": "amplification A = max|psi_A|/psi_a0"},
        )
        if err is not None:
            data_vars["amplification_error"] = (
                dims,
                err / amp,
                _error_attrs("amplification A", "1"),
            )
    return xr.Dataset(data_vars=data_vars, coords=_coords(grid, tu), attrs=_attrs(grid, tu))


def _coords(grid: _Grid, tu: str) -> dict:
    amp_long = (
        "gamma = psi_a0/dalpha"
        if grid.amp_name == "gamma"
        else "precursor amplitude psi_a0 (angle/alpha)"
    )
    coords = {
        "rate": (
            "rate",
            grid.rates,
            {"units": f"1/({tu})", "long_name": "unloading rate |dmu/dt|"},
        ),
        "rate_natural": (
            "rate",
            grid.rates_nat,
            {"units": "1/(natural time)", "long_name": "rate per natural time"},
        ),
        "dalpha": (
            "dalpha",
            grid.dalphas,
            {"units": "1", "long_name": "imperfection delta alpha/alpha"},
        ),
        grid.amp_name: (grid.amp_name, grid.amps, {"units": "1", "long_name": amp_long}),
        "phase": ("phase", grid.phases, {"units": "rad", "long_name": "precursor phase"}),
    }
    if grid.amp_name == "gamma":
        coords["psi_a0"] = (
            ("dalpha", "gamma"),
            np.asarray(grid.amp_table),
            {"units": "1", "long_name": "precursor amplitude psi_a0 = gamma |dalpha|"},
        )
    return coords


def _error_attrs(what: str, units: str) -> dict:
    return {
        "units": units,
        "long_name": f"estimated integration error of {what} (2 |value(tol) - value(tol/100)|)",
    }


def _variable_attrs(tu: str) -> dict:
    tunits = {"units": tu}
    return {
        "window_end": dict(tunits, long_name="end of the window"),
        "at_window_end": {
            "units": "1",
            "long_name": "max |psi_A| lies on the window's end (still growing when it closed)",
        },
        "max_abs_psi_a_error": _error_attrs("max |psi_A|", "1"),
        "t_snap_error": _error_attrs("t_snap", tu),
        "mu_snap_error": _error_attrs("mu_snap", "1"),
        "t_max_error": _error_attrs("t_max", tu),
        "max_abs_psi_a": {"units": "1", "long_name": "max |psi_A| over the window"},
        "psi_a_at_max": {"units": "1", "long_name": "psi_A at the maximum of |psi_A| (signed)"},
        "t_snap": dict(tunits, long_name="snap instant (first upward zero of psi_S)"),
        "mu_snap": {"units": "1", "long_name": "mu at the snap"},
        "t_max": dict(tunits, long_name="time of max |psi_A|"),
        "f_min": {"units": "1", "long_name": "min of f = b1 - b2 mu + b3 psi_S^2 over the window"},
        "t_fmin": dict(tunits, long_name="time of min f"),
        "nstep": {"units": "1", "long_name": "accepted integrator steps"},
        "nfev": {"units": "1", "long_name": "right-hand-side evaluations"},
    }


def _attrs(grid: _Grid, tu: str) -> dict:
    from .. import __version__

    b = grid.base
    win = b.window if isinstance(b.window, str) else f"({b.window[0]}, {b.window[1]}) {tu}"
    return {
        "title": "vmtruss unloading sweep",
        "model": b.model,
        "protocol": b.protocol,
        "mu0": float(b.mu0),
        "beta": float(b.beta),
        "l0c": float(b.l0c),
        "alpha": float(b.alpha) if b.alpha is not None else "none",
        "t_osc": float(b.t_osc),
        "time_unit": b.time_unit,
        "window": win,
        "t_ramp": float(b.t_ramp),
        "t_ramp_units": tu,
        "rtol": float(b.rtol),
        "atol": float(b.atol),
        "method": b.method,
        "integrator": "DOP853",
        "error_estimate": int(b.error_estimate),
        "n_cases": grid.n,
        "vmtruss_version": __version__,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "conventions": "truss.dynamics._protocols (natural time t^ = alpha sqrt(k/m) t; "
        "t_osc units: t^/t_osc)",
    }


_FAST_KEYS = (
    "max_abs_psi_a",
    "psi_a_at_max",
    "t_snap",
    "mu_snap",
    "t_max",
    "window_end",
    "at_window_end",
    "f_min",
    "t_fmin",
    "nstep",
    "nfev",
)
_DTYPES = {"nstep": np.int64, "nfev": np.int64, "at_window_end": bool}


def _fast_inputs(grid: _Grid):
    """Initial states, parameter vectors and rates of every case, flattened in grid order."""
    nr, nd, na, nph = grid.shape
    y_list, p_list = [], []
    for j in range(nd):
        for k in range(na):
            exp = grid.exps[j, k]
            y_list.append(exp.initial_states(grid.rates_nat[:, None], grid.phases[None, :]))
            p_list.append(np.asarray(exp.params(exp.mu0), dtype=float))
    nstate = y_list[0].shape[-1]
    y0 = np.empty((nr, nd, na, nph, nstate))
    params = np.empty((nr, nd, na, nph, p_list[0].size))
    for idx, (y, p) in enumerate(zip(y_list, p_list, strict=True)):
        j, k = divmod(idx, na)
        y0[:, j, k] = y
        params[:, j, k] = p
    rate = np.broadcast_to(grid.rates_nat[:, None, None, None], grid.shape).reshape(grid.n)
    return y0.reshape(grid.n, nstate), params.reshape(grid.n, -1), rate


def _run_fast(grid: _Grid, n_workers, progress, chunk):
    y0, params, rate = _fast_inputs(grid)
    n, exp0 = grid.n, grid.exps[0, 0]
    out = {k: np.empty(n, dtype=_DTYPES.get(k, float)) for k in _FAST_KEYS}
    runs = [exp0] + ([exp0.tightened()] if exp0.error_estimate else [])
    if len(runs) > 1:
        out.update({f"{k}_error": np.empty(n) for k in _ERROR_VALUES})
    with _progress(n * len(runs), progress, "sweep (compiled)") as bar:
        for s in range(0, n, chunk):
            e = min(n, s + chunk)
            res = []
            for exp in runs:
                try:
                    res.append(
                        integrate_fast_batch(
                            exp.model,
                            y0[s:e],
                            params[s:e],
                            mu0=exp.mu0,
                            rate_natural=rate[s:e],
                            protocol=exp.protocol,
                            t_ramp=exp.t_ramp_natural,
                            window=exp.window_natural,
                            t_osc=exp.t_osc,
                            rtol=exp.rtol,
                            atol=exp.atol,
                            n_threads=n_workers,
                        )
                    )
                except (RuntimeError, ValueError) as exc:
                    raise type(exc)(_locate(exc, s, grid)) from None
                bar.update(e - s)
            for k in _FAST_KEYS:
                out[k][s:e] = res[0][k]
            if len(runs) > 1:
                for k in _ERROR_VALUES:
                    out[f"{k}_error"][s:e] = exp0.estimated_error(res[0][k], res[1][k])
    return out


def _locate(exc, offset, grid: _Grid) -> str:
    """The error message of a failed batch, with the failing case's grid coordinates."""
    import re

    msg = str(exc)
    m = re.match(r"case (\d+): (.*)", msg, flags=re.S)
    if not m:
        return msg
    i = offset + int(m.group(1))
    ir, j, k, ip = np.unravel_index(i, grid.shape)
    exp, r = grid.exps[j, k], grid.rates_nat[ir]
    return (
        f"sweep case rate={r * exp.unit_scale:.6g} per {exp.time_unit} "
        f"(natural {r:.6g}), dalpha={exp.dalpha:.6g}, psi_a0={exp.psi_a0:.6g}, "
        f"phase={grid.phases[ip]:.6g} rad: {m.group(2)}"
    )


def _reference_cases(grid: _Grid) -> list:
    return [
        grid.base.replace(
            rate=float(r), dalpha=float(d), psi_a0=float(grid.amp_table[j, k]), phase=float(ph)
        )
        for r in grid.rates
        for j, d in enumerate(grid.dalphas)
        for k in range(grid.amps.size)
        for ph in grid.phases
    ]


def _die_with_parent(parent_pid: int) -> None:
    """Initializer of the reference path's worker processes: make each worker die with the
    process that started it, even when that one is killed with SIGKILL (which runs no cleanup
    and would otherwise leave the workers blocked on their queue forever).

    On Linux the kernel sends the worker SIGKILL when its parent exits
    (``prctl(PR_SET_PDEATHSIG, SIGKILL)``; strictly, when the parent *thread* that started the
    worker exits, which is the thread running the sweep, alive as long as the pool). Elsewhere
    this is a no-op, and the workers of a killed sweep may keep running until they are ended by
    hand.
    """
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes
        import signal

        pr_set_pdeathsig = 1  # <linux/prctl.h>
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(pr_set_pdeathsig, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):  # no libc prctl: keep the default behaviour
        return
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)


def _run_reference(grid: _Grid, n_workers, progress):
    from concurrent.futures import ProcessPoolExecutor

    cases = _reference_cases(grid)
    n = len(cases)
    keys = ["max_abs_psi_a", "t_snap", "mu_snap", "t_max", "window_end", "at_window_end"]
    if grid.base.error_estimate:
        keys += [f"{k}_error" for k in _ERROR_VALUES]
    out = {k: np.empty(n, dtype=_DTYPES.get(k, float)) for k in keys}

    def store(i, res):
        for k in keys:
            out[k][i] = np.nan if res[k] is None else res[k]  # None: no snap in the window

    with _progress(n, progress, "sweep (reference)") as bar:
        if n_workers == 1 or n == 1:
            for i, c in enumerate(cases):
                store(i, _reference_case(c))
                bar.update(1)
        else:
            import multiprocessing as mp

            ctx = mp.get_context("spawn")
            with ProcessPoolExecutor(
                max_workers=n_workers,
                mp_context=ctx,
                initializer=_die_with_parent,
                initargs=(os.getpid(),),
            ) as pool:
                chunksize = max(1, n // (8 * n_workers))
                for i, res in enumerate(pool.map(_reference_case, cases, chunksize=chunksize)):
                    store(i, res)
                    bar.update(1)
    return out
