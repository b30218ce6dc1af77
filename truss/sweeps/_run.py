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

from ..validation import ParameterError, as_choice, as_int_in_range
from ._grid import as_axis

__all__ = ["sweep", "METHODS"]

METHODS: tuple[str, ...] = ("fast", "reference")


def _progress(total, enabled, desc):
    from tqdm.auto import tqdm

    return tqdm(total=total, disable=not enabled, desc=desc, unit="run", leave=False)


def _reference_case(kwargs: dict) -> tuple:
    """One reference-path experiment (top level so a process pool can pickle it)."""
    from ..dynamics import simulate

    r = simulate(**kwargs, method="reference")
    return r.max_abs_psi_a, r.t_snap_natural, r.mu_snap, r.t_max, r.t_snap


def sweep(
    rate,
    *,
    phase=0.0,
    dalpha=1e-3,
    gamma=None,
    psi_a0=None,
    mu0: float = 0.35,
    protocol: str = "rest",
    model: str = "linear",
    beta: float = 0.110,
    l0c: float = 0.655,
    alpha: float | None = None,
    t_osc: float = 9.477,
    time_unit: str = "t_osc",
    window="through-snap",
    t_ramp: float = 1.0,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    method: str = "fast",
    n_workers: int | None = None,
    progress: bool = True,
    chunk: int = 2048,
):
    """Run a grid of unloading experiments.

    Parameters
    ----------
    rate : float or sequence of float
        Unloading rates ``|dμ/dt|`` (> 0) per ``time_unit``: per ``t_osc`` (the paper's
        ``|μ̇|``, default) or per natural time ``t̂ = α √(k/m) t``.
    phase : float or sequence of float
        Precursor phases ``φ`` in radians (see :mod:`truss.dynamics._protocols`); use
        :func:`truss.sweeps.phase_grid` for an equispaced grid on ``[0, 2π)``.
    dalpha : float or sequence of float
        Imperfections ``δα̂ = δα/α`` (dimensionless).
    gamma : float or sequence of float, optional
        ``γ = ψ_A⁰/δα̂ >= 0`` (the paper's ratio): ``ψ_A⁰ = γ |δα̂|``. Default ``0``.
    psi_a0 : float or sequence of float, optional
        Precursor amplitudes ``ψ_A⁰ >= 0`` instead of ``gamma`` (exclusive with it).
    mu0, protocol, model, beta, l0c, alpha, t_osc, time_unit, window, t_ramp
        As in :func:`truss.dynamics.simulate` (``t_osc`` in natural time units; a window pair and
        ``t_ramp`` in ``time_unit``).
    rtol, atol : float
        Integrator tolerances (both paths use DOP853).
    method : {"fast", "reference"}
        ``"fast"``: compiled C++ on ``n_workers`` threads; ``"reference"``: SciPy ``solve_ivp``
        in a pool of ``n_workers`` processes.
    n_workers : int, optional
        Threads or processes (default ``os.cpu_count()``).
    progress : bool
        Show a tqdm progress bar.
    chunk : int
        Cases per compiled batch call (granularity of the progress bar).

    Returns
    -------
    xarray.Dataset
        Dimensions ``(rate, dalpha, gamma | psi_a0, phase)``. Variables: ``max_abs_psi_a``,
        ``t_snap``, ``mu_snap``, ``t_max`` (times in ``time_unit``), ``growth`` (``max|ψ_A|/δα̂``,
        when no ``δα̂`` is 0), ``amplification`` (``max|ψ_A|/ψ_A⁰``, when no ``ψ_A⁰`` is 0); the
        fast path adds ``psi_a_at_max`` (signed), ``f_min``, ``t_fmin`` (minimum of
        ``f = b1 - b2 μ + b3 ψ_S²`` over the window), ``nstep``, ``nfev``. Coordinates carry
        units in ``attrs["units"]``; the dataset's attrs record every setting.
    """
    import xarray as xr

    from ..dynamics import _setup

    method = as_choice("method", method, METHODS)
    if n_workers is None:
        n_workers = os.cpu_count() or 1
    n_workers = as_int_in_range("n_workers", n_workers, 1, 1024)
    chunk = as_int_in_range("chunk", chunk, 1, 10_000_000)
    tu_name = "t_osc" if time_unit == "t_osc" else "natural time"
    rates = as_axis(f"rate (per {tu_name})", rate, positive=True)
    phases = as_axis("phase (radians)", phase)
    dalphas = as_axis("dalpha", dalpha)
    if gamma is not None and psi_a0 is not None:
        raise ParameterError("give either gamma (= psi_a0/dalpha) or psi_a0, not both")
    if psi_a0 is not None:
        amp_name = "psi_a0"
        amps = as_axis("psi_a0", psi_a0, nonnegative=True)
        amp_table = np.broadcast_to(amps[None, :], (dalphas.size, amps.size))
    else:
        amp_name = "gamma"
        amps = as_axis("gamma", 0.0 if gamma is None else gamma, nonnegative=True)
        if np.any(dalphas == 0) and np.any(amps > 0):
            raise ParameterError(
                "gamma = psi_a0/dalpha is undefined for dalpha = 0; sweep psi_a0 instead"
            )
        amp_table = np.abs(dalphas)[:, None] * amps[None, :]  # psi_a0 for (dalpha, gamma)

    common = dict(
        mu0=mu0,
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
    # Validate the whole set-up once per (dalpha, amplitude) and build the initial states.
    exps = {}
    for j, d in enumerate(dalphas):
        for k in range(amps.size):
            exps[j, k] = _setup.make_experiment(
                float(rates[0]), dalpha=float(d), psi_a0=float(amp_table[j, k]), phase=0.0, **common
            )
    for r in rates[1:]:  # rate-dependent checks (e.g. its unit), cheap
        _setup.make_experiment(
            float(r), dalpha=float(dalphas[0]), psi_a0=float(amp_table[0, 0]), **common
        )
    exp0 = exps[0, 0]
    scale = exp0.unit_scale  # natural time per time unit
    shape = (rates.size, dalphas.size, amps.size, phases.size)
    n = int(np.prod(shape))

    if method == "fast":
        data = _run_fast(exps, rates / scale, phases, shape, n_workers, progress, chunk, rtol, atol)
    else:
        data = _run_reference(
            rates, phases, dalphas, amp_table, shape, common, n_workers, progress, rtol, atol, scale
        )

    tu = "t_osc" if time_unit == "t_osc" else "natural time"
    coords = {
        "rate": ("rate", rates, {"units": f"1/({tu})", "long_name": "unloading rate |dmu/dt|"}),
        "rate_natural": (
            "rate",
            rates / scale,
            {"units": "1/(natural time)", "long_name": "rate per natural time"},
        ),
        "dalpha": (
            "dalpha",
            dalphas,
            {"units": "1", "long_name": "imperfection delta alpha/alpha"},
        ),
        amp_name: (
            amp_name,
            amps,
            {
                "units": "1",
                "long_name": "gamma = psi_a0/dalpha"
                if amp_name == "gamma"
                else "precursor amplitude psi_a0 (angle/alpha)",
            },
        ),
        "phase": ("phase", phases, {"units": "rad", "long_name": "precursor phase"}),
    }
    if amp_name == "gamma":
        coords["psi_a0"] = (
            ("dalpha", "gamma"),
            np.asarray(amp_table),
            {"units": "1", "long_name": "precursor amplitude psi_a0 = gamma |dalpha|"},
        )
    dims = ("rate", "dalpha", amp_name, "phase")
    tunits = {"units": tu}
    var_attrs = {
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
    data_vars = {}
    for key, arr in data.items():
        vals = arr.reshape(shape)
        if key in ("t_snap", "t_max", "t_fmin"):
            vals = vals / scale
        data_vars[key] = (dims, vals, var_attrs[key])
    vmax = data["max_abs_psi_a"].reshape(shape)
    if np.all(dalphas != 0):
        data_vars["growth"] = (
            dims,
            vmax / dalphas[None, :, None, None],
            {"units": "1", "long_name": "growth G = max|psi_A|/dalpha"},
        )
    if np.all(amp_table > 0):
        data_vars["amplification"] = (
            dims,
            vmax / np.asarray(amp_table)[None, :, :, None],
            {"units": "1", "long_name": "amplification A = max|psi_A|/psi_a0"},
        )
    from .. import __version__

    win = window if isinstance(window, str) else f"({window[0]}, {window[1]}) {tu}"
    attrs = {
        "title": "vmtruss unloading sweep",
        "model": model,
        "protocol": protocol,
        "mu0": float(mu0),
        "beta": float(beta),
        "l0c": float(l0c),
        "alpha": float(alpha) if alpha is not None else "none",
        "t_osc": float(exp0.t_osc),
        "time_unit": time_unit,
        "window": win,
        "t_ramp": float(t_ramp),
        "t_ramp_units": tu,
        "rtol": float(rtol),
        "atol": float(atol),
        "method": method,
        "integrator": "DOP853",
        "n_cases": n,
        "vmtruss_version": __version__,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "conventions": "truss.dynamics._protocols (natural time t^ = alpha sqrt(k/m) t; "
        "t_osc units: t^/t_osc)",
    }
    return xr.Dataset(data_vars=data_vars, coords=coords, attrs=attrs)


def _run_fast(exps, rates_nat, phases, shape, n_workers, progress, chunk, rtol, atol):
    from ..dynamics import _setup
    from ..dynamics._fast import integrate_fast_batch

    nr, nd, na, nph = shape
    exp0 = exps[0, 0]
    y_list, p_list = [], []
    for j in range(nd):
        for k in range(na):
            exp = exps[j, k]
            y = _setup.initial_state(exp, rates_nat[:, None], phases[None, :])  # (nr, nph, N)
            y_list.append(y)
            p_list.append(np.asarray(exp.params(exp.mu0), dtype=float))
    nstate = y_list[0].shape[-1]
    y0 = np.empty((nr, nd, na, nph, nstate))
    params = np.empty((nr, nd, na, nph, p_list[0].size))
    for idx, (y, p) in enumerate(zip(y_list, p_list, strict=True)):
        j, k = divmod(idx, na)
        y0[:, j, k] = y
        params[:, j, k] = p
    n = nr * nd * na * nph
    y0 = y0.reshape(n, nstate)
    params = params.reshape(n, -1)
    rate = np.broadcast_to(rates_nat[:, None, None, None], shape).reshape(n)
    keys = (
        "max_abs_psi_a",
        "psi_a_at_max",
        "t_snap",
        "mu_snap",
        "t_max",
        "f_min",
        "t_fmin",
        "nstep",
        "nfev",
    )
    out = {k: np.empty(n, dtype=np.int64 if k in ("nstep", "nfev") else float) for k in keys}
    window = exp0.window
    with _progress(n, progress, "sweep (compiled)") as bar:
        for s in range(0, n, chunk):
            e = min(n, s + chunk)
            try:
                res = integrate_fast_batch(
                    exp0.model,
                    y0[s:e],
                    params[s:e],
                    mu0=exp0.mu0,
                    rate_natural=rate[s:e],
                    protocol=exp0.protocol,
                    t_ramp=exp0.t_ramp_natural,
                    window=window,
                    t_osc=exp0.t_osc,
                    rtol=rtol,
                    atol=atol,
                    n_threads=n_workers,
                )
            except (RuntimeError, ValueError) as exc:
                raise type(exc)(_locate(exc, s, shape, rates_nat, exps, phases)) from None
            for k in keys:
                out[k][s:e] = res[k]
            bar.update(e - s)
    return out


def _locate(exc, offset, shape, rates_nat, exps, phases) -> str:
    """The error message of a failed batch, with the failing case's grid coordinates."""
    import re

    msg = str(exc)
    m = re.match(r"case (\d+): (.*)", msg, flags=re.S)
    if not m:
        return msg
    i = offset + int(m.group(1))
    ir, j, k, ip = np.unravel_index(i, shape)
    exp = exps[j, k]
    return (
        f"sweep case rate={rates_nat[ir] * exp.unit_scale:.6g} per {exp.time_unit} "
        f"(natural {rates_nat[ir]:.6g}), dalpha={exp.dalpha:.6g}, psi_a0={exp.psi_a0:.6g}, "
        f"phase={phases[ip]:.6g} rad: {m.group(2)}"
    )


def _run_reference(
    rates, phases, dalphas, amp_table, shape, common, n_workers, progress, rtol, atol, scale
):
    from concurrent.futures import ProcessPoolExecutor

    cases = []
    for r in rates:
        for j, d in enumerate(dalphas):
            for k in range(amp_table.shape[1]):
                for ph in phases:
                    cases.append(
                        dict(
                            common,
                            rate=float(r),
                            dalpha=float(d),
                            psi_a0=float(amp_table[j, k]),
                            phase=float(ph),
                            rtol=rtol,
                            atol=atol,
                        )
                    )
    n = len(cases)
    out = {k: np.empty(n) for k in ("max_abs_psi_a", "t_snap", "mu_snap", "t_max")}

    def store(i, res):
        vmax, t_snap_nat, mu_snap, t_max, _ = res
        out["max_abs_psi_a"][i] = vmax
        out["t_snap"][i] = t_snap_nat
        out["mu_snap"][i] = mu_snap
        out["t_max"][i] = t_max * scale  # simulate returns time_unit; stored natural here

    with _progress(n, progress, "sweep (reference)") as bar:
        if n_workers == 1 or n == 1:
            for i, c in enumerate(cases):
                store(i, _reference_case(c))
                bar.update(1)
        else:
            import multiprocessing as mp

            ctx = mp.get_context("spawn")
            with ProcessPoolExecutor(max_workers=n_workers, mp_context=ctx) as pool:
                chunksize = max(1, n // (8 * n_workers))
                for i, res in enumerate(pool.map(_reference_case, cases, chunksize=chunksize)):
                    store(i, res)
                    bar.update(1)
    return out
