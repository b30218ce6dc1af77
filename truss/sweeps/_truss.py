"""Truss points of a sweep: one block of the grid on the compiled batch or the SciPy reference.

Every grid point is the experiment of :func:`truss.dynamics.simulate` with the template's
fields and the point's rate, ``δα̂``, ``ψ_A⁰`` and phase (same protocol definitions, same
initial state from :func:`truss.dynamics.initial_state`). The compiled path integrates a whole
block in one call of :func:`truss.dynamics.run_fast_batch` (the block's experiments with the
points' rates and phases); a block whose batch fails is rerun case by case so that only the
failing points are recorded as failed.
"""

from __future__ import annotations

import re
from functools import lru_cache

import numpy as np

from ..dynamics import simulate
from ..dynamics._fast import BatchArguments, batch_arguments, run_batch
from ._definition import SweepDefinition

__all__ = ["variables", "coords", "dataset_attrs", "compute_block", "locate"]

#: Values of every case whose integration error is estimated (``<name>_error`` variables).
ERROR_VALUES = ("max_abs_psi_a", "t_snap", "mu_snap", "t_max")

FAST_KEYS = (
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
REFERENCE_KEYS = ("max_abs_psi_a", "t_snap", "mu_snap", "t_max", "window_end", "at_window_end")
DTYPES = {"nstep": np.int64, "nfev": np.int64, "at_window_end": bool}
TIME_KEYS = ("t_snap", "t_max", "t_fmin", "window_end", "t_snap_error", "t_max_error")


# ---------------------------------------------------------------------------- the grid
class Grid:
    """The grid of a truss definition, with one validated experiment per ``(δα̂, amplitude)``
    (the rate and phase enter only the initial state)."""

    def __init__(self, d: SweepDefinition):
        self.base = d.template
        self.rates, self.dalphas, self.amps, self.phases = d.axes
        self.amp_name = d.amp_name
        if d.amp_name == "psi_a0":
            self.amp_table = np.broadcast_to(
                self.amps[None, :], (self.dalphas.size, self.amps.size)
            )
        else:
            self.amp_table = np.abs(self.dalphas)[:, None] * self.amps[None, :]  # ψ_A⁰(δα̂, γ)
        self.scale = self.base.unit_scale  # natural time per time unit
        self.rates_nat = self.rates / self.scale
        self.shape = d.shape
        self.error_estimate = self.base.error_estimate

    @lru_cache(maxsize=4096)  # noqa: B019 - one grid per definition, kept by _grid's cache
    def exp(self, j: int, k: int):
        return self.base.replace(
            rate=float(self.rates[0]),
            dalpha=float(self.dalphas[j]),
            psi_a0=float(self.amp_table[j, k]),
            phase=0.0,
        )

    @property
    def has_growth(self) -> bool:
        return bool(np.all(self.dalphas != 0))

    @property
    def has_amplification(self) -> bool:
        return bool(np.all(self.amp_table > 0))


@lru_cache(maxsize=8)
def grid(d: SweepDefinition) -> Grid:
    """The grid of ``d`` (cached per process: a worker builds each experiment once)."""
    return Grid(d)


# ---------------------------------------------------------------------------- metadata
def _error_attrs(what: str, units: str) -> dict:
    return {
        "units": units,
        "long_name": f"estimated integration error of {what} (2 |value(tol) - value(tol/100)|)",
    }


def _time_unit(d: SweepDefinition) -> str:
    return "t_osc" if d.template.time_unit == "t_osc" else "natural time"


def _variable_attrs(tu: str) -> dict:
    tunits = {"units": tu}
    return {
        "max_abs_psi_a": {"units": "1", "long_name": "max |psi_A| over the window"},
        "psi_a_at_max": {"units": "1", "long_name": "psi_A at the maximum of |psi_A| (signed)"},
        "t_snap": dict(tunits, long_name="snap instant (first upward zero of psi_S)"),
        "mu_snap": {"units": "1", "long_name": "mu at the snap"},
        "t_max": dict(tunits, long_name="time of max |psi_A|"),
        "window_end": dict(tunits, long_name="end of the window"),
        "at_window_end": {
            "units": "1",
            "long_name": "max |psi_A| lies on the window's end (still growing when it closed)",
        },
        "f_min": {"units": "1", "long_name": "min of f = b1 - b2 mu + b3 psi_S^2 over the window"},
        "t_fmin": dict(tunits, long_name="time of min f"),
        "nstep": {"units": "1", "long_name": "accepted integrator steps"},
        "nfev": {"units": "1", "long_name": "right-hand-side evaluations"},
        "max_abs_psi_a_error": _error_attrs("max |psi_A|", "1"),
        "t_snap_error": _error_attrs("t_snap", tu),
        "mu_snap_error": _error_attrs("mu_snap", "1"),
        "t_max_error": _error_attrs("t_max", tu),
        "growth": {"units": "1", "long_name": "growth G = max|psi_A|/dalpha"},
        "growth_error": _error_attrs("growth G", "1"),
        "amplification": {"units": "1", "long_name": "amplification A = max|psi_A|/psi_a0"},
        "amplification_error": _error_attrs("amplification A", "1"),
    }


def variables(d: SweepDefinition) -> dict:
    """``{name: (dtype, attrs)}`` of the grid variables of a truss sweep, in storage order."""
    g = grid(d)
    keys = list(FAST_KEYS if g.base.method == "fast" else REFERENCE_KEYS)
    if g.error_estimate:
        keys += [f"{k}_error" for k in ERROR_VALUES]
    for name, present in (("growth", g.has_growth), ("amplification", g.has_amplification)):
        if present:
            keys += [name] + ([f"{name}_error"] if g.error_estimate else [])
    attrs = _variable_attrs(_time_unit(d))
    return {k: (np.dtype(DTYPES.get(k, float)), attrs[k]) for k in keys}


def coords(d: SweepDefinition) -> dict:
    """Coordinates ``{name: (dims, values, attrs)}`` of a truss sweep."""
    g, tu = grid(d), _time_unit(d)
    amp_long = (
        "gamma = psi_a0/dalpha"
        if g.amp_name == "gamma"
        else "precursor amplitude psi_a0 (angle/alpha)"
    )
    out = {
        "rate": ("rate", g.rates, {"units": f"1/({tu})", "long_name": "unloading rate |dmu/dt|"}),
        "rate_natural": (
            "rate",
            g.rates_nat,
            {"units": "1/(natural time)", "long_name": "rate per natural time"},
        ),
        "dalpha": (
            "dalpha",
            g.dalphas,
            {"units": "1", "long_name": "imperfection delta alpha/alpha"},
        ),
        g.amp_name: (g.amp_name, g.amps, {"units": "1", "long_name": amp_long}),
        "phase": ("phase", g.phases, {"units": "rad", "long_name": "precursor phase"}),
    }
    if g.amp_name == "gamma":
        out["psi_a0"] = (
            ("dalpha", "gamma"),
            np.array(g.amp_table),
            {"units": "1", "long_name": "precursor amplitude psi_a0 = gamma |dalpha|"},
        )
    return out


def dataset_attrs(d: SweepDefinition) -> dict:
    """The settings of a truss sweep as dataset attributes."""
    b, tu = d.template, _time_unit(d)
    win = b.window if isinstance(b.window, str) else f"({b.window[0]}, {b.window[1]}) {tu}"
    return {
        "title": "vmtruss unloading sweep",
        "sweep_model": "truss",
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
        "integrator": "DOP853" if b.method == "fast" else b.integrator,
        "error_estimate": int(b.error_estimate),
        "n_cases": d.n_points,
        "conventions": "truss.dynamics._protocols (natural time t^ = alpha sqrt(k/m) t; "
        "t_osc units: t^/t_osc)",
    }


# ---------------------------------------------------------------------------- computation
def compute_block(d: SweepDefinition, sl: tuple[slice, ...], n_threads: int = 1) -> dict:
    """The variables of the points ``sl`` of the grid.

    Returns
    -------
    dict
        ``values`` (``{name: array of the block's shape}``, NaN / 0 / False where a point
        failed), ``status`` (int8: 1 done, 2 failed) and ``messages`` (``{flat index in the
        block: message}`` of the failed points).
    """
    g = grid(d)
    if g.base.method == "fast":
        raw, failed = _fast_block(g, sl, n_threads)
    else:
        raw, failed = _reference_block(g, sl)
    return _finish(d, g, sl, raw, failed)


def _block_axes(g: Grid, sl):
    return [np.arange(s.start, s.stop) for s in sl]


def _fast_inputs(g: Grid, sl) -> BatchArguments:
    """The compiled batch's arguments of the block: its points in C order, each the experiment
    of its ``(δα̂, amplitude)`` with the point's rate and phase."""
    ir, jd, ka, ip = _block_axes(g, sl)
    exps = [g.exp(int(j), int(k)) for j in jd for k in ka]
    cases = [e for _ in ir for e in exps for _ in ip]
    rate = np.repeat(g.rates[ir], len(exps) * ip.size)
    phase = np.tile(g.phases[ip], ir.size * len(exps))
    return batch_arguments(cases, rate=rate, phase=phase)


def _batch_or_cases(args: BatchArguments, n_threads, failed: dict, what: str):
    """One batch; if the core fails on some case, the cases one by one (the failures recorded
    in ``failed``); cases without a snap are recorded as failed too."""
    n = args.n
    try:
        res = run_batch(args, n_threads=n_threads, require_snap=False)
    except RuntimeError:
        res = None
    if res is None:
        res = {
            k: np.full(n, _blank(DTYPES.get(k, float)), dtype=DTYPES.get(k, float))
            for k in FAST_KEYS
        }
        res["snapped"] = np.zeros(n, dtype=bool)
        res["mu_final"] = np.full(n, np.nan)
        for i in range(n):
            try:
                one = run_batch(args.take(slice(i, i + 1)), n_threads=1, require_snap=False)
            except RuntimeError as exc:
                failed.setdefault(i, f"{what}{_strip_case(str(exc))}")
                continue
            for key, column in res.items():
                column[i] = one[key][0]
    if args.shared["window"] == "interval":  # a window pair does not need the snap (simulate)
        return res
    for i in np.nonzero(~np.asarray(res["snapped"], dtype=bool))[0]:
        if int(i) not in failed:
            failed[int(i)] = (
                f"{what}no snap-through (upward zero crossing of psi_S) before the end of the "
                f"unloading (mu = {float(res['mu_final'][i]):.6g}); the experiment is ill-posed"
            )
    return res


def _blank(dtype):
    dtype = np.dtype(dtype)
    if dtype.kind == "b":
        return False
    if np.issubdtype(dtype, np.integer):
        return 0
    return np.nan


def _strip_case(msg: str) -> str:
    m = re.match(r"case \d+: (.*)", msg, flags=re.S)
    return m.group(1) if m else msg


def _fast_block(g: Grid, sl, n_threads):
    args = _fast_inputs(g, sl)
    failed: dict[int, str] = {}
    res = _batch_or_cases(args, n_threads, failed, "")
    raw = {k: np.asarray(res[k]) for k in FAST_KEYS}
    if g.error_estimate:
        tight = _batch_or_cases(args.tightened(), n_threads, failed, "error-estimate run: ")
        for k in ERROR_VALUES:
            raw[f"{k}_error"] = args.experiment.estimated_error(res[k], tight[k])
    return raw, failed


def reference_case(exp) -> dict:
    """One reference-path experiment; times in natural time."""
    r = simulate(exp)
    s = exp.unit_scale
    out = {
        "max_abs_psi_a": r.max_abs_psi_a,
        "t_snap": r.t_snap_natural,
        "mu_snap": r.mu_snap,
        "t_max": r.t_max * s,  # simulate returns time_unit; natural here
        "window_end": r.window[1] * s,
        "at_window_end": r.at_window_end,
    }
    if r.errors:  # empty without an error estimate
        for key in ERROR_VALUES:
            err = r.errors[key]
            out[f"{key}_error"] = err * s if key in ("t_snap", "t_max") else err
    return out


def _reference_block(g: Grid, sl):
    ir, jd, ka, ip = _block_axes(g, sl)
    keys = list(REFERENCE_KEYS) + ([f"{k}_error" for k in ERROR_VALUES] if g.error_estimate else [])
    n = ir.size * jd.size * ka.size * ip.size
    raw = {k: np.full(n, _blank(DTYPES.get(k, float)), dtype=DTYPES.get(k, float)) for k in keys}
    failed: dict[int, str] = {}
    for i, (r, j, k, p) in enumerate((r, j, k, p) for r in ir for j in jd for k in ka for p in ip):
        try:
            exp = g.base.replace(
                rate=float(g.rates[r]),
                dalpha=float(g.dalphas[j]),
                psi_a0=float(g.amp_table[j, k]),
                phase=float(g.phases[p]),
            )
            res = reference_case(exp)
        except (RuntimeError, ValueError, ArithmeticError) as exc:
            failed[i] = str(exc)
            continue
        for key in keys:
            raw[key][i] = np.nan if res[key] is None else res[key]
    return raw, failed


def _finish(d, g: Grid, sl, raw: dict, failed: dict) -> dict:
    """Block-shaped variables in the time unit, the growth and amplification, the status."""
    ir, jd, ka, ip = _block_axes(g, sl)
    shape = (ir.size, jd.size, ka.size, ip.size)
    specs = variables(d)
    values = {}
    for key, (dtype, _) in specs.items():
        if key in raw:
            v = np.asarray(raw[key]).astype(dtype, copy=True).reshape(shape)
            if key in TIME_KEYS:
                v = v / g.scale
            values[key] = v
    vmax, err = values["max_abs_psi_a"], values.get("max_abs_psi_a_error")
    if "growth" in specs:
        dd = g.dalphas[jd][None, :, None, None]
        values["growth"] = vmax / dd
        if err is not None:
            values["growth_error"] = err / np.abs(dd)
    if "amplification" in specs:
        amp = np.asarray(g.amp_table)[np.ix_(jd, ka)][None, :, :, None]
        values["amplification"] = vmax / amp
        if err is not None:
            values["amplification_error"] = err / amp
    status = np.ones(shape, dtype=np.int8)
    flat = status.reshape(-1)
    for i in failed:
        flat[i] = 2
    for v in values.values():  # a failed point holds no partial numbers
        vf = v.reshape(-1)
        for i in failed:
            vf[i] = _blank(v.dtype)
    return {"values": values, "status": status, "messages": dict(failed)}


def locate(d: SweepDefinition, index: tuple[int, ...]) -> str:
    """The grid coordinates of a point, for messages."""
    g = grid(d)
    ir, j, k, ip = index
    return (
        f"rate={g.rates[ir]:.6g} per {g.base.time_unit}, dalpha={g.dalphas[j]:.6g}, "
        f"psi_a0={float(g.amp_table[j, k]):.6g}, phase={g.phases[ip]:.6g} rad"
    )
