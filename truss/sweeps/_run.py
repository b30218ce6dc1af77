"""Parameter sweeps of unloading experiments -> labelled ``xarray.Dataset`` or a zarr store.

A sweep is the full grid ``rate × δα̂ × amplitude × phase`` (the amplitude axis is either
``γ = ψ_A⁰/δα̂``, the paper's choice, or ``ψ_A⁰`` itself; for the rod the pulse force). Every
truss grid point is one experiment of :func:`truss.dynamics.simulate` (same protocol
definitions, same initial state from :func:`truss.dynamics.initial_state`); every rod point one
run of :func:`truss.rod.run`. :func:`sweep` and :func:`rod_sweep` build the
:class:`~truss.sweeps.SweepDefinition` and run it with :func:`~truss.sweeps.run_sweep`, in
memory or into a resumable store (``out=``), locally or on Dask (``scheduler=``).
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np

from .. import rod
from ..dynamics import Experiment, as_experiment
from ..validation import ParameterError
from ._budget import check_size
from ._definition import RodTemplate, SweepDefinition
from ._engine import run_sweep
from ._grid import as_axis

__all__ = [
    "sweep",
    "rod_sweep",
    "truss_definition",
    "rod_definition",
    "SWEEP_DEFAULTS",
]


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
    chunk: int | None = None,
    out=None,
    scheduler=None,
    max_points: int | None = None,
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
        Local threads (``method="fast"``: compiled C++) or processes (``"reference"``: SciPy
        ``solve_ivp``); default ``os.cpu_count()``.
    progress : bool
        Show a tqdm progress bar.
    chunk : int, optional
        Points per block: one task of the executor and one chunk of the store (default 256-2048
        for the compiled batch, 4 for the reference path).
    out : str or path-like, optional
        A zarr store (folder) to write the sweep into, block by block; rerunning with the same
        ``out`` computes only the blocks not yet done, a different sweep is refused
        (:func:`truss.sweeps.run_sweep`). Default: in memory.
    scheduler : str or executor, optional
        ``"local"`` (default), ``"local:N"`` (a Dask LocalCluster of N workers) or
        ``"tcp://HOST:PORT"`` (:func:`truss.sweeps.as_executor`; needs the ``sweeps`` extra).
    max_points : int, optional
        The size budget: a grid of more points is refused before anything is allocated
        (default 10⁷, about 2 GB of dataset; see :mod:`truss.sweeps._budget`).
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
        ``f = b1 - b2 μ + b3 ψ_S²`` over the window), ``nstep``, ``nfev``. ``status`` (int8:
        1 computed, 2 failed) records every point's outcome: a point that cannot be
        integrated holds NaN, and its message is in ``error_message`` (present when some point
        failed), while the others complete (a
        :class:`RuntimeWarning` names the first failure). Coordinates carry units in
        ``attrs["units"]``; the dataset's attrs record every setting, the definition and its
        provenance.
    """
    d = truss_definition(experiment, rate, phase, dalpha, gamma, psi_a0, kwargs, max_points)
    return _finished(d, out, scheduler, n_workers, chunk, progress, max_points)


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


def truss_definition(
    experiment=None,
    rate=None,
    phase=None,
    dalpha=None,
    gamma=None,
    psi_a0=None,
    kwargs=None,
    max_points=None,
) -> SweepDefinition:
    """The :class:`SweepDefinition` of a truss sweep, from the arguments of :func:`sweep`
    (a grid of more than ``max_points`` points is refused, see :func:`sweep`)."""
    base, (rates, phases, dalphas, amp_name, amps) = _base_and_axes(
        experiment, rate, phase, dalpha, gamma, psi_a0, dict(kwargs or {})
    )
    sizes = {"rate": rates.size, "dalpha": dalphas.size, amp_name: amps.size, "phase": phases.size}
    check_size("truss", sizes, max_points)
    template = base.replace(rate=float(rates[0]), dalpha=0.0, psi_a0=0.0, phase=0.0)
    return SweepDefinition("truss", template, rates, dalphas, amps, phases, amp_name)


#: The rod's default arch and protocol of a sweep where they differ from the dataclasses'.
ROD_DEFAULTS = {"window": "snap"}


def rod_definition(
    arch=None,
    protocol=None,
    *,
    rate=None,
    dalpha=0.0,
    force=None,
    gamma=None,
    phase=0.0,
    error_estimate: bool = True,
    accuracy: float | None = None,
    mesh_error: bool = False,
    max_points: int | None = None,
) -> SweepDefinition:
    """The :class:`SweepDefinition` of a rod sweep (see :func:`rod_sweep`)."""

    arch = rod.ArchSpec() if arch is None else arch
    protocol = rod.Protocol(**ROD_DEFAULTS) if protocol is None else protocol
    amp = ("gamma", gamma) if gamma is not None else ("force", force)
    sizes = {
        "rate": np.size(protocol.rate if rate is None else rate),
        "dalpha": np.size(dalpha),
        amp[0]: np.size(0.0 if amp[1] is None else amp[1]),
        "phase": np.size(phase),
    }
    check_size("rod", sizes, max_points)
    template = RodTemplate(arch, protocol, error_estimate, accuracy, mesh_error)
    rates = as_axis("rate (per t*)", protocol.rate if rate is None else rate, positive=True)
    for r in rates:  # the rod's own range check, naming the rate
        rod.Protocol(**{**_proto_fields(protocol), "rate": float(r)})
    dalphas = as_axis("dalpha", dalpha)
    for dd in dalphas:
        rod.ArchSpec(**{**_proto_fields(arch), "dalpha": float(dd)})
    phases = as_axis("phase (radians)", phase)
    if np.any((phases < 0) | (phases >= 2 * math.pi)):
        raise ParameterError("phase (radians) of a rod sweep must lie in [0, 2 pi)")
    if gamma is not None:
        if force is not None:
            raise ParameterError("give either force or gamma for a rod sweep, not both")
        gammas = as_axis("gamma", gamma, nonnegative=True)
        if np.any(dalphas == 0):
            raise ParameterError(
                "gamma = theta_pulse/(alpha dalpha) is undefined for dalpha = 0; "
                "sweep force instead"
            )
        return SweepDefinition("rod", template, rates, dalphas, gammas, phases, "gamma")
    forces = as_axis("force (B/L^3)", 0.0 if force is None else force)
    return SweepDefinition("rod", template, rates, dalphas, forces, phases, "force")


def _proto_fields(obj) -> dict:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}


def rod_sweep(
    arch=None,
    protocol=None,
    *,
    rate=None,
    dalpha=0.0,
    force=None,
    gamma=None,
    phase=0.0,
    error_estimate: bool = True,
    accuracy: float | None = None,
    mesh_error: bool = False,
    n_workers: int | None = None,
    progress: bool = True,
    chunk: int | None = None,
    out=None,
    scheduler=None,
    max_points: int | None = None,
):
    """Run a grid of rod experiments (:func:`truss.rod.run`).

    Parameters
    ----------
    arch : truss.rod.ArchSpec, optional
        The strip (default ``ArchSpec()``: α = 0.1, 101 nodes); its ``dalpha`` is the grid's.
    protocol : truss.rod.Protocol, optional
        The unloading (default ``Protocol(window="snap")``); ``rate``, ``force``,
        ``force_duration`` and ``t_hold`` are set per point.
    rate : float or sequence of float, optional
        ``|μ̇|`` per t* (default the protocol's).
    dalpha : float or sequence of float
        Imperfections ``δα̂``.
    force : float or sequence of float, optional
        Body force ``F`` (B/L³) of the precursor pulse (half an antisymmetric period ``T_A``
        at fixed μ0); default 0: no precursor.
    gamma : float or sequence of float, optional
        Instead of ``force``: target ratios ``γ``; the pulse's force is set so that the free
        oscillation it leaves in the perfect arch has amplitude ``γ α |δα̂|`` (the truss's
        ``ψ_A⁰ = γ |δα̂|``; see :mod:`truss.sweeps._rod`). Needs every ``δα̂ ≠ 0``.
    phase : float or sequence of float
        Precursor phases in ``[0, 2π)``: the ends are held ``φ/(2π) T_A`` after the pulse.
    error_estimate : bool
        Second run of every point at half the time step: ``<name>_error``.
    accuracy, mesh_error : optional
        The rod's own error control instead (:func:`truss.rod.run`: step doubling to a
        relative ``accuracy`` on θ_max, Richardson in the nodes); see :class:`RodTemplate`.
    n_workers, progress, chunk, out, scheduler
        As for :func:`sweep` (rod blocks default to 4 points).
    max_points : int, optional
        The size budget (default 10⁵ rod points, about a day of one core; see
        :mod:`truss.sweeps._budget`).

    Returns
    -------
    xarray.Dataset
        Dimensions ``(rate, dalpha, force | gamma, phase)``; ``theta_max``, ``theta_osc``
        (rad), ``amplification`` 𝒜, ``growth`` G, ``gamma_measured = θ_osc/δα`` (and the
        ``force`` used, for a ``gamma`` axis), ``mu_snap``,
        ``t_snap``, ``t_theta_max`` (t*, from the start of the unloading), their
        ``_error`` estimates, step counts, ``status`` and ``error_message`` (see
        :mod:`truss.sweeps._rod`).
    """
    d = rod_definition(
        arch,
        protocol,
        rate=rate,
        dalpha=dalpha,
        force=force,
        gamma=gamma,
        phase=phase,
        error_estimate=error_estimate,
        accuracy=accuracy,
        mesh_error=mesh_error,
        max_points=max_points,
    )
    return _finished(d, out, scheduler, n_workers, chunk, progress, max_points)


def _finished(d: SweepDefinition, out, scheduler, n_workers, chunk, progress, max_points):
    """Run ``d`` and return its dataset (a warning names the first failed point)."""
    run = run_sweep(
        d,
        out=out,
        executor=scheduler,
        n_workers=n_workers,
        chunk=chunk,
        progress=progress,
        max_points=max_points,
    )
    ds = run.dataset()
    if not run.failed_total:  # every point computed: no messages to carry
        ds = ds.drop_vars("error_message")
    else:
        first = run.first_failure or "see the error_message variable"
        warnings.warn(
            f"{run.failed_total} of {run.n_points} sweep points failed (NaN, status 2); "
            f"first: {first}",
            RuntimeWarning,
            stacklevel=3,
        )
    return ds
