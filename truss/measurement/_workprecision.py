"""Work-precision measurements: time per run against error, for every computational path.

Each path computes one well-defined quantity at several tolerances; its error is measured
against a converged reference computed in the same run, and its time is the median over
repeats, measured side by side in the same process (so ratios between paths are meaningful on
a noisy machine; absolute seconds are this machine's).

Paths (``path`` of a row):

* ``compiled-DOP853`` — the compiled core (``method="fast"``) on the generated right-hand side;
* ``scipy-RK45``, ``scipy-DOP853``, ``scipy-LSODA``, ``scipy-Radau`` — SciPy's ``solve_ivp``
  (``method="reference"``) on the generated right-hand side and Jacobian;
  quantity: max|ψ_A| over the first stroke of the reference experiment
  (:data:`REFERENCE_EXPERIMENT`), per model (``linear``, ``quartic``, ``exact`` at α = 0.1);
  ``tolerance`` is ``rtol`` (``atol = 1e-3 rtol``);
* ``asymptotic-closed-form`` — the closed form of the critical equation at ``digits`` decimal
  digits (``tolerance = 10**-digits``), on a grid of τ; error against 40 digits;
* ``asymptotic-ode`` — SciPy DOP853 on the critical equation (``tolerance`` is ``rtol``); error
  against the closed form at 30 digits;
* ``rod`` — the discrete-elastic-rod solver (Newmark-β); ``tolerance`` is the time step in t*,
  ``nodes`` the mesh; quantity θ_max of an unloading at 0.5 per t*; error against the finest
  run of the set (smaller step and more nodes).
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass

import numpy as np

from asymptotics import CriticalSolution, solve_dop853

from .. import rod
from ..dynamics import Experiment, simulate
from ..validation import ParameterError

__all__ = ["REFERENCE_EXPERIMENT", "Row", "measure", "PATHS"]

#: The reference experiment of the truss paths (per t_osc; δα̂ = 1e-3, γ = 1, adiabatic start,
#: first-stroke window: the regime of the paper's Fig. 6a).
REFERENCE_EXPERIMENT = {
    "rate": 0.05,
    "dalpha": 1e-3,
    "psi_a0": 1e-3,
    "protocol": "adiabatic",
    "window": "first-stroke",
}

PATHS = (
    "compiled-DOP853",
    "scipy-RK45",
    "scipy-DOP853",
    "scipy-LSODA",
    "scipy-Radau",
    "asymptotic-closed-form",
    "asymptotic-ode",
    "rod",
)

#: The exact truss of the work-precision rows is at this clamp angle (radians).
EXACT_ALPHA = 0.1


@dataclass(frozen=True)
class Row:
    """One work-precision point.

    Attributes
    ----------
    path, model : str
        The computational path and the model rung it integrates.
    tolerance : float
        Its accuracy setting (``rtol``; ``10**-digits``; the rod's time step in t*).
    error : float
        Relative error of the quantity against the converged reference.
    seconds : float
        Median wall time of one run.
    repeats : int
        Number of timed runs.
    quantity : str
        What was measured.
    nodes : int or None
        The rod's mesh (rod rows only).
    """

    path: str
    model: str
    tolerance: float
    error: float
    seconds: float
    repeats: int
    quantity: str
    nodes: int | None = None

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _median_time(fn, repeats: int, budget: float = 2.0):
    """(value of fn(), median seconds): at least ``repeats`` runs, more while within budget."""
    times, value = [], None
    start = time.perf_counter()
    while len(times) < repeats or (time.perf_counter() - start < budget / 4 and len(times) < 200):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
        if time.perf_counter() - start > budget and len(times) >= 3:
            break
    return value, statistics.median(times), len(times)


def _experiment(model: str, **kw):
    extra = {"alpha": EXACT_ALPHA} if model == "exact" else {}
    return Experiment(**REFERENCE_EXPERIMENT, model=model, error_estimate=False, **extra, **kw)


def _truss_rows(models, tolerances, scipy_tolerances, repeats, progress) -> list[Row]:
    rows = []
    for model in models:
        base = _experiment(model)
        # converged reference: the compiled core at rtol 1e-13, checked against SciPy DOP853
        ref = simulate(base.replace(method="fast", rtol=1e-13, atol=1e-16)).max_abs_psi_a
        check = simulate(
            base.replace(method="reference", integrator="DOP853", rtol=1e-12, atol=1e-15)
        ).max_abs_psi_a
        if abs(check - ref) > 1e-9 * abs(ref):
            raise RuntimeError(
                f"work-precision reference of model {model!r} not converged: compiled "
                f"{ref!r} against SciPy DOP853 {check!r}"
            )
        paths = [("compiled-DOP853", "fast", None, tolerances)]
        paths += [
            (f"scipy-{m}", "reference", m, scipy_tolerances[m])
            for m in ("RK45", "DOP853", "LSODA", "Radau")
        ]
        for path, method, integrator, tols in paths:
            for tol in tols:
                kw = {"method": method, "rtol": tol, "atol": 1e-3 * tol}
                if integrator:
                    kw["integrator"] = integrator
                exp = base.replace(**kw)
                simulate(exp)  # warm the experiment's caches (start state, module)
                value, sec, n = _median_time(
                    lambda exp=exp: simulate(exp).max_abs_psi_a, repeats if method == "fast" else 3
                )
                err = abs(value - ref) / abs(ref)
                rows.append(Row(path, model, tol, err, sec, n, "max_abs_psi_a"))
                progress(rows[-1])
    return rows


def _asymptotic_rows(digit_list, ode_tolerances, repeats, progress) -> list[Row]:
    c, tau_i, n_grid = 0.3855, 4.0, 100
    taus = np.linspace(-tau_i, 4.0, n_grid)
    ref_sol = CriticalSolution(c, tau_i, digits=40)
    ref = ref_sol.evaluate(taus, "phi_da")
    scale = float(np.max(np.abs(ref)))
    rows = []
    for digits in digit_list:
        sol = CriticalSolution(c, tau_i, digits=digits)
        value, sec, n = _median_time(lambda sol=sol: sol.evaluate(taus, "phi_da"), 1, budget=4.0)
        err = float(np.max(np.abs(value - ref))) / scale
        rows.append(
            Row("asymptotic-closed-form", "closed-form", 10.0**-digits, err, sec, n, "phi_da")
        )
        progress(rows[-1])
    y0, dy0 = float(ref_sol.y0), float(ref_sol.dy0)
    for rtol in ode_tolerances:

        def run(rtol=rtol):
            res = solve_dop853(c, -tau_i, y0, dy0, float(taus[-1]), rtol=rtol, atol=1e-3 * rtol)
            return res.sol(taus)[0]

        value, sec, n = _median_time(run, repeats)
        err = float(np.max(np.abs(value - ref))) / scale
        rows.append(Row("asymptotic-ode", "closed-form", rtol, err, sec, n, "phi_da"))
        progress(rows[-1])
    return rows


def _rod_rows(meshes, steps, progress) -> list[Row]:
    def theta_max(nodes, dt):
        arch = rod.ArchSpec(alpha=0.1, dalpha=1e-3, n_nodes=nodes)
        return rod.run(arch, rod.Protocol(mu0=0.35, rate=0.5, dt=dt)).theta_max

    ref = theta_max(max(meshes) * 2 - 1, min(steps) / 2)
    rows = []
    for nodes in meshes:
        for dt in steps:
            value, sec, n = _median_time(lambda n_=nodes, d=dt: theta_max(n_, d), 1, budget=3.0)
            err = abs(value - ref) / abs(ref)
            rows.append(Row("rod", "rod", dt, err, sec, n, "theta_max", nodes=nodes))
            progress(rows[-1])
    return rows


def measure(*, quick: bool = False, paths=None, progress=None) -> list[Row]:
    """Measure the work-precision rows.

    Parameters
    ----------
    quick : bool
        A reduced set (fewer tolerances, models and rod meshes; a few minutes on 2 cores).
    paths : iterable of str, optional
        Restrict to these paths (default: all of :data:`PATHS`).
    progress : callable, optional
        Called with each :class:`Row` as it is measured.

    Returns
    -------
    list of Row
    """
    paths = set(PATHS if paths is None else paths)
    unknown = paths - set(PATHS)
    if unknown:
        raise ParameterError(
            f"paths must be among {', '.join(PATHS)} (got {', '.join(sorted(unknown))})"
        )
    progress = progress or (lambda row: None)
    rows: list[Row] = []
    truss_paths = {p for p in paths if p.startswith(("compiled", "scipy"))}
    if truss_paths:
        if quick:
            models, tols = ("linear", "exact"), (1e-5, 1e-7, 1e-9, 1e-11)
            sci = {
                "RK45": (1e-5, 1e-7),
                "DOP853": (1e-5, 1e-8),
                "LSODA": (1e-5, 1e-8),
                "Radau": (1e-5, 1e-7),
            }
        else:
            models = ("linear", "quartic", "exact")
            tols = tuple(10.0**-k for k in range(4, 13))
            sci = {
                "RK45": (1e-4, 1e-5, 1e-6, 1e-7, 1e-8),
                "DOP853": (1e-4, 1e-6, 1e-8, 1e-10, 1e-11),
                "LSODA": (1e-4, 1e-6, 1e-8, 1e-10),
                "Radau": (1e-4, 1e-5, 1e-6, 1e-7, 1e-8),
            }
        sci = {m: (t if f"scipy-{m}" in truss_paths else ()) for m, t in sci.items()}
        if "compiled-DOP853" not in truss_paths:
            tols = ()
        rows += _truss_rows(models, tols, sci, 20 if quick else 50, progress)
    if paths & {"asymptotic-closed-form", "asymptotic-ode"}:
        digits = (16, 24) if quick else (16, 20, 24, 30)
        odes = (1e-6, 1e-9, 1e-12) if quick else tuple(10.0**-k for k in range(4, 14))
        if "asymptotic-closed-form" not in paths:
            digits = ()
        if "asymptotic-ode" not in paths:
            odes = ()
        rows += _asymptotic_rows(digits, odes, 5, progress)
    if "rod" in paths:
        meshes, steps = ((51,), (0.005, 0.0025)) if quick else ((51, 101), (0.005, 0.0025, 0.00125))
        rows += _rod_rows(meshes, steps, progress)
    for row in rows:
        if not (math.isfinite(row.error) and math.isfinite(row.seconds)):
            raise RuntimeError(f"work-precision row is not finite: {row}")
    return rows
