"""``vmtruss sweep``: a grid of unloading experiments (rate × δα̂ × amplitude × phase), truss or
rod, locally or on Dask, in memory, into a NetCDF file or into a resumable zarr store."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys

import numpy as np

from ..codegen import MODELS
from ..dynamics import WINDOWS
from ..sweeps import (
    SWEEP_DEFAULTS,
    as_executor,
    export_netcdf,
    max_over_phase,
    phase_grid,
    rod_definition,
    run_sweep,
    truss_definition,
)
from ..sweeps._budget import check_size
from ..sweeps._executors import parse_scheduler
from ..sweeps._extras import require_dask, require_netcdf, require_store
from ..sweeps._grid import grid_spec
from ..validation import PSI_A0_MAX, ParameterError
from . import print_json
from ._args import UserError, add_experiment_file, add_json, in_range, int_in_range, renamed
from ._options import add_experiment_options, experiment_from_args, experiment_options
from ._paths import add_out, check_out_file
from ._rod_options import ROD_OPTIONS, add_rod_options
from ._simulate import window_end_warning

_GRID_HELP = "a list 'a,b,c', a range 'lo:hi:n' or a log range 'lo:hi:n:log'"

#: The grid's axes: (dest, option, help). ``rate`` is ``--rates``, the others are fields too.
AXES = (
    (
        "rates",
        "--rates",
        f"unloading rates |dmu/dt| > 0 per --time-unit (rod: per t*): {_GRID_HELP}",
    ),
    ("dalpha", "--dalpha", "imperfections dalpha = delta alpha/alpha (default 0.001; rod: 0)"),
    (
        "gamma",
        "--gamma",
        "gamma = psi_A^0/dalpha >= 0 (default 0; exclusive with --psi-a0); rod: the pulse's "
        "free oscillation theta/(alpha dalpha), exclusive with --force",
    ),
    ("psi_a0", "--psi-a0", "precursor amplitudes psi_A^0 >= 0 instead of --gamma (truss)"),
    (
        "force",
        "--force",
        "rod: body force (B/L^3) of the precursor pulse, half an antisymmetric period at mu0 "
        "(default 0: no precursor); the measured gamma = theta_osc/delta alpha is reported",
    ),
)
#: The fields of the experiment that are axes of the grid (given by the axes' options).
AXIS_FIELDS = ("rate", "dalpha", "psi_a0", "phase")
#: How the errors of the definition name the axes: by their options.
AXIS_OPTIONS = {
    "rate": "--rates",
    "dalpha": "--dalpha",
    "psi_a0": "--psi-a0",
    "gamma": "--gamma",
    "force": "--force",
    "phase": "--nphase",
}
#: The truss's experiment options of a sweep whose help differs from the other commands'.
TRUSS_OVERRIDES = {
    "model": {
        "choices": (*MODELS, "rod"),
        "help": "truss model level (default {default}) or 'rod' (the discrete elastic rod of "
        "`vmtruss rod`)",
    },
    "alpha": {
        "type": in_range("--alpha", 0, 1, lo_open=True, hi_open=True),
        "help": "clamp angle alpha in radians (truss: exact model only; rod: default 0.1)",
    },
    "window": {
        "choices": (*WINDOWS, "snap"),
        "help": "window of the maximum (truss default first-stroke, see `vmtruss simulate`; rod "
        "default snap: to the end of the snap motion; 'snap' is the rod's only)",
    },
    "method": {
        "choices": ("fast", "reference"),
        "help": "truss: compiled C++ threads (default) or the SciPy reference in processes",
    },
    "time_unit": {"help": "unit of --rates, --t-ramp and output times (truss) (default {default})"},
}
#: The rod's options of a sweep (the rod's arch and protocol; the rest are shared or axes).
ROD_ONLY = ("nodes", "extensibility", "dt", "accuracy", "mesh_error")
#: Experiment options that also set the rod's experiment.
SHARED = ("mu0", "model", "alpha", "window", "error_estimate")


def _grid(name):
    def convert(text):
        try:
            return grid_spec(text, name)
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = name
    return convert


def register(subparsers) -> None:
    """Add the ``sweep`` sub-command."""
    p = subparsers.add_parser(
        "sweep",
        help="run a grid of unloading experiments (truss or rod; local or Dask; resumable)",
        description="Run the unloading experiment of `vmtruss simulate` (or, with --model rod, "
        "of `vmtruss rod`) on the grid --rates x --dalpha x (--gamma | --psi-a0 | --force) x "
        "phases. --out STORE.zarr writes a resumable zarr store block by block (rerun the same "
        "command to complete an interrupted sweep; nothing done is computed again); --out "
        "FILE.nc writes NetCDF at the end. --scheduler local:N or tcp://HOST:PORT runs the "
        "blocks on Dask. Truss rates and times are in --time-unit: 't_osc' (the paper's "
        "t~ = t^/t_osc, default) or 'natural' (t^ = alpha sqrt(k/m) t); rod rates per t*; phases "
        f"in radians. Grids are {_GRID_HELP}.",
    )
    for dest, flag, help in AXES:
        p.add_argument(flag, dest=dest, type=_grid(flag), required=dest == "rates", help=help)
    p.add_argument(
        "--nphase",
        type=int_in_range("--nphase", 1, 100000),
        default=1,
        help="number of equispaced precursor phases in [0, 2 pi) (default 1: phase 0)",
    )
    p.add_argument(
        "--envelope",
        action="store_true",
        help="also report (and save to NetCDF) the phase envelope (max over phases)",
    )
    add_experiment_options(
        p, exclude=AXIS_FIELDS, defaults=SWEEP_DEFAULTS, overrides=TRUSS_OVERRIDES
    )
    add_rod_options(
        p,
        ROD_ONLY,
        prefix="rod: ",
        concrete=False,
        help={
            "accuracy": "the rod's error control, step doubling until the estimated relative "
            "error of theta_max is at most this, in (0, 0.5] (the values and <name>_error are "
            "then the rod's)"
        },
    )
    _add_execution_options(p)
    add_out(
        p,
        "a zarr store (folder ending in .zarr: written block by block, resumable; an existing "
        "store must hold the same sweep) or a NetCDF file (ending in .nc, written atomically at "
        "the end); its folder must exist (checked before the sweep starts)",
        metavar="STORE.zarr|FILE.nc",
    )
    p.add_argument(
        "--export",
        default=None,
        metavar="FILE.nc",
        help="also write the finished sweep to this NetCDF file (atomically)",
    )
    add_experiment_file(p)
    add_json(p, "print a one-object JSON summary")
    p.set_defaults(func=_main)


def _add_execution_options(p) -> None:
    """Where and how the blocks run."""
    p.add_argument(
        "--workers",
        type=int_in_range("--workers", 1, 1024),
        default=None,
        help="local threads/processes (default: all local cores)",
    )
    p.add_argument(
        "--scheduler",
        default="local",
        metavar="local|local:N|tcp://HOST:PORT",
        help="where the blocks run: 'local' (embedded, default), 'local:N' (a Dask "
        "LocalCluster of N single-threaded worker processes) or 'tcp://HOST:PORT' (a running "
        "Dask scheduler; its workers need vmtruss installed)",
    )
    p.add_argument(
        "--chunk",
        type=int_in_range("--chunk", 1, 10_000_000),
        default=None,
        help="points per block, the unit of work and of storage (default 256-2048 for the compiled "
        "truss path, 4 for the reference path and the rod; an existing store keeps its own)",
    )
    p.add_argument(
        "--max-points",
        type=int_in_range("--max-points", 1, 10**15),
        default=None,
        help="the size budget: a sweep of more points is refused before anything is allocated "
        "(default 10000000 for the truss, about 200 bytes a point in memory; 100000 for the rod)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _finite_or_none(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _only(rod: bool) -> tuple:
    """The (dest, option) pairs that do not apply to a rod sweep (``rod``) or a truss sweep."""
    if rod:
        shared = (*SHARED, *AXIS_FIELDS)
        truss = [(o.name, o.flag) for o in experiment_options() if o.name not in shared]
        return (("psi_a0", "--psi-a0"), *truss, ("experiment", "--experiment"))
    return (("force", "--force"), *((o.dest, o.flag) for o in ROD_OPTIONS if o.dest in ROD_ONLY))


def _check_model_options(args, rod: bool) -> None:
    for dest, option in _only(rod):
        if getattr(args, dest, None) is not None:
            which = "--model rod" if rod else "a truss sweep (use --model rod)"
            raise UserError(f"{option} does not apply to {which}")
    if rod and args.gamma is not None and args.force is not None:
        raise UserError("give --gamma or --force for --model rod, not both")
    if rod and args.window in ("first-stroke", "unstable-region", "to-zero"):
        raise UserError(
            f"--window {args.window} is a truss window; the rod's are to-snap, snap, through-snap"
        )
    if not rod and args.window == "snap":
        raise UserError("--window snap is the rod's; the truss's default is first-stroke")


def _check_extras(args, kind) -> None:
    """The optional libraries the options need (one line naming the option and the extra)."""
    if kind == "zarr":
        require_store(f"--out {args.out!r}")
    elif kind == "netcdf":
        require_netcdf(f"--out {args.out!r}")
    if args.export is not None:
        require_netcdf(f"--export {args.export!r}")
    if parse_scheduler(args.scheduler, name="--scheduler")[0] != "local":
        require_dask(f"--scheduler {args.scheduler!r}")


#: The grid options (dest), built after the size check.
_GRIDS = ("rates", "dalpha", "gamma", "psi_a0", "force")


def _check_size(args, rod: bool) -> None:
    """Refuse, before any grid is built, a sweep over the budget of ``--max-points``."""
    amp = next((n for n in ("gamma", "psi_a0", "force") if getattr(args, n) is not None), None)
    sizes = {"rates": args.rates.size}
    sizes["dalpha"] = 1 if args.dalpha is None else args.dalpha.size
    sizes[amp or "gamma"] = 1 if amp is None else getattr(args, amp).size
    sizes["phases"] = args.nphase
    check_size("rod" if rod else "truss", sizes, args.max_points, option="--max-points")


def _build_grids(args) -> None:
    for dest in _GRIDS:
        spec = getattr(args, dest, None)
        if spec is not None:
            setattr(args, dest, spec.values())


def _definition(args):
    """The sweep's experiment (truss; None for the rod) and definition, every point checked."""
    phases = phase_grid(args.nphase)
    if args.model == "rod":
        return None, _rod_definition(args, phases)
    if args.gamma is not None and args.psi_a0 is not None:
        raise UserError("give --gamma or --psi-a0, not both")
    exp = experiment_from_args(args, SWEEP_DEFAULTS, skip=AXIS_FIELDS)
    no_amplitude = args.gamma is None and args.psi_a0 is None
    dalpha = args.dalpha
    if dalpha is None and args.experiment is None:
        dalpha = 1e-3  # the sweep's default imperfection
    gamma = 0.0 if no_amplitude else args.gamma
    try:
        d = truss_definition(
            exp, args.rates, phases, dalpha, gamma, args.psi_a0, {}, args.max_points
        )
    except ParameterError as exc:
        raise _axis_error(exc) from None
    _check_truss_points(d)
    return exp, d


def _axis_error(exc: ParameterError) -> ParameterError:
    """An error about an axis, naming its option."""
    msg = str(exc).replace("sweep psi_a0 instead", "use --psi-a0 instead")
    msg = msg.replace("sweep force instead", "use --force instead")
    return renamed(ParameterError(msg), AXIS_OPTIONS)


def _extremes(values) -> list[float]:
    a = np.asarray(values, dtype=float)
    return sorted({float(a.min()), float(a.max())})


def _check_truss_points(d) -> None:
    """Every point of a truss grid is a valid experiment (the checks are intervals, monotonic
    in each axis, so the smallest and largest value of each axis are checked)."""
    t = d.template
    flags = {o.name: o.flag for o in experiment_options()}
    checks = [("rate", x) for x in _extremes(d.rate)] + [("dalpha", x) for x in _extremes(d.dalpha)]
    if d.amp_name == "psi_a0":
        checks += [("psi_a0", x) for x in _extremes(d.amplitude)]
    for field, x in checks:
        try:
            t.replace(**{field: x})
        except ParameterError as exc:
            raise renamed(exc, {**flags, **AXIS_OPTIONS}) from None
    if d.amp_name == "gamma":
        g, da = max(d.amplitude), max(abs(x) for x in d.dalpha)
        if g * da > PSI_A0_MAX:
            raise ParameterError(
                f"--gamma {g:g} at --dalpha {da:g} gives the precursor amplitude psi_A^0 = "
                f"gamma |dalpha| = {g * da:g}, which must be in [0, {PSI_A0_MAX:g}]"
            )


def _rod_definition(args, phases):
    """The rod sweep's definition, every point checked (see :func:`_check_rod_points`)."""
    from ..rod import ArchSpec, Protocol  # lazy: loads mpmath, only for --model rod

    arch_kw = {"alpha": args.alpha, "n_nodes": args.nodes, "extensibility": args.extensibility}
    proto_kw = {"mu0": args.mu0, "dt": args.dt, "window": args.window or "snap"}
    names = {"n_nodes": "--nodes", "alpha": "--alpha", "extensibility": "--extensibility"}
    names.update(mu0="--mu0", dt="--dt", rate="--rates")
    try:
        arch = ArchSpec(**{k: x for k, x in arch_kw.items() if x is not None})
        proto = Protocol(
            rate=float(args.rates[0]), **{k: x for k, x in proto_kw.items() if x is not None}
        )
    except ParameterError as exc:
        raise renamed(exc, names) from None
    try:
        d = rod_definition(
            arch,
            proto,
            rate=args.rates,
            dalpha=0.0 if args.dalpha is None else args.dalpha,
            force=args.force,
            gamma=args.gamma,
            phase=phases,
            error_estimate=args.error_estimate is not False,
            accuracy=args.accuracy,
            mesh_error=bool(args.mesh_error),
            max_points=args.max_points,
        )
    except ParameterError as exc:
        raise _axis_error(renamed(exc, {"accuracy": "--accuracy"})) from None
    _check_rod_points(d)
    return d


def _check_rod_points(d) -> None:
    """What fails every point of a rod grid before its time loop starts: the mesh of the mesh
    error estimate, and the inverted equilibrium at mu0 of the largest imperfections."""
    from ..rod import (  # lazy: loads mpmath, only for --model rod
        MESH_ERROR_MIN_NODES,
        arch_equilibrium,
    )

    t = d.template
    if t.mesh_error and t.arch.n_nodes < MESH_ERROR_MIN_NODES:
        raise ParameterError(
            f"--mesh-error needs --nodes >= {MESH_ERROR_MIN_NODES} (got {t.arch.n_nodes}): the "
            "coarse mesh of the estimate, (nodes + 1)/2 nodes, must hold the inverted state"
        )
    for dalpha in _extremes(d.dalpha):
        try:
            arch_equilibrium(dataclasses.replace(t.arch, dalpha=dalpha), t.protocol.mu0)
        except ParameterError as exc:
            raise ParameterError(f"--dalpha {dalpha:g} is refused: {exc}") from None


def _progress(args) -> bool:
    if args.no_progress:
        return False
    return not args.json or sys.stderr.isatty()


def _main(args) -> int:
    """Check every option, run the sweep, write its outputs and print its summary."""
    rod = args.model == "rod"
    _check_model_options(args, rod)
    kind = None if args.out is None else check_out_file(args.out)
    if args.export is not None:
        check_out_file(args.export, "--export", zarr_ok=False)
    _check_extras(args, kind)  # before anything starts
    _check_size(args, rod)  # before any grid is built
    _build_grids(args)
    exp, d = _definition(args)
    run, ds, env = _run(args, d, kind, rod)
    summary = _summary(args, d, exp, ds, run, env)
    if run.failed:
        print(
            f"warning: {run.failed} of the {run.n_points} points failed (NaN, status 2, their "
            f"message in error_message); first: {run.first_failure or run.task_errors[:1]}",
            file=sys.stderr,
        )
    if not rod and summary.get("n_at_window_end"):
        what = f"max|psi_A| of {summary['n_at_window_end']} of the {summary['n_cases']} experiments"
        print(window_end_warning(what, summary["window"]), file=sys.stderr)
    if args.json:
        print_json(summary)
    else:
        _print_text(summary, rod)
    return 0


def _run(args, d, kind, rod: bool):
    """Run the sweep and write its NetCDF outputs; returns the run, its dataset and the phase
    envelope (or None)."""
    store = args.out.rstrip("/") if kind == "zarr" else None
    executor = as_executor(args.scheduler, n_workers=args.workers, name="--scheduler")
    try:
        run = run_sweep(
            d,
            out=store,
            executor=executor,
            chunk=args.chunk,
            progress=_progress(args),
            name="--out",
        )
    except OSError as exc:  # the folder vanished or the disk is full meanwhile
        raise UserError(f"cannot write --out {args.out!r}: {exc.strerror or exc}") from None
    finally:
        executor.close()
    ds = run.dataset()
    env = max_over_phase(ds) if args.envelope and not rod else None
    to_save = ds
    if env is not None:
        to_save = ds.assign(
            envelope_max_abs_psi_a=env["max_abs_psi_a"], envelope_best_phase=env["best_phase"]
        )
    try:
        if kind == "netcdf":
            export_netcdf(to_save, args.out)
        if args.export is not None:
            export_netcdf(to_save, args.export)
    except OSError as exc:
        raise UserError(f"cannot write the NetCDF output: {exc.strerror or exc}") from None
    return run, ds, env


def _summary(args, d, exp, ds, run, env) -> dict:
    """The JSON-able summary of a finished sweep."""
    rod = d.model == "rod"
    main = "theta_max" if rod else "max_abs_psi_a"
    vmax = ds[main]
    values = vmax.values
    summary = {
        "n_cases": d.n_points,
        "dims": {dim: int(ds.sizes[dim]) for dim in d.dims},
        **run.summary(),
        "out": str(args.out) if args.out is not None else None,
        "export": args.export,
        "sweep_model": d.model,
        "definition_sha256": d.digest,
        "provenance": json.loads(ds.attrs["provenance"]),
    }
    if np.any(np.isfinite(values)):
        k = np.unravel_index(int(np.nanargmax(values)), vmax.shape)
        summary["argmax"] = {
            dim: float(ds[dim].values[i]) for dim, i in zip(vmax.dims, k, strict=True)
        }
        summary[f"{main}_max"] = float(np.nanmax(values))
        summary[f"{main}_min"] = float(np.nanmin(values))
    else:
        summary["argmax"] = None
        summary[f"{main}_max"] = summary[f"{main}_min"] = None
    for key in ("growth", "amplification", f"{main}_error"):
        if key in ds and np.any(np.isfinite(ds[key].values)):
            summary[f"{key}_max"] = _finite_or_none(np.nanmax(ds[key].values))
    if rod:
        t = d.template
        summary.update(
            model="rod",
            rate_unit="1/t*",
            time_unit="t*",
            window=t.protocol.window,
            arch={"alpha": t.arch.alpha, "n_nodes": t.arch.n_nodes},
            dt=t.protocol.dt,
            mu0=t.protocol.mu0,
            error_estimate=t.error_estimate,
        )
        if np.any(np.isfinite(ds["mu_snap"].values)):
            summary["mu_snap_range"] = [
                float(np.nanmin(ds["mu_snap"].values)),
                float(np.nanmax(ds["mu_snap"].values)),
            ]
        return summary
    summary.update(
        method=exp.method,
        model=exp.model,
        protocol=exp.protocol,
        time_unit=exp.time_unit,
        rate_unit=f"1/{'t_osc' if exp.time_unit == 't_osc' else 'natural time'}",
        window=exp.window if isinstance(exp.window, str) else list(exp.window),
        experiment=exp.as_dict(),
        n_at_window_end=int(ds["at_window_end"].sum()),
    )
    summary["wall_time_s"] = run.seconds
    if env is not None:
        summary["envelope_max_abs_psi_a"] = [
            _finite_or_none(v) for v in env["max_abs_psi_a"].values.ravel()
        ]
    return summary


def _print_text(summary: dict, rod: bool) -> None:
    """The text summary of a finished sweep."""
    main = "theta_max" if rod else "max_abs_psi_a"
    what = "rod" if rod else summary["method"]
    print(
        f"vmtruss sweep: {summary['n_cases']} experiments ({what}) in {summary['seconds']:.3g} s "
        f"on {summary['executor']['executor']}: computed {summary['computed']}, reused "
        f"{summary['reused']}, failed {summary['failed']}; dims {summary['dims']}"
    )
    if summary.get("recomputed"):
        print(
            f"  {summary['recomputed']} points of blocks whose stored data failed their "
            "checksum were computed again"
        )
    if summary[f"{main}_max"] is not None:
        unit = " rad" if rod else ""
        print(
            f"  {main} in [{summary[f'{main}_min']:.6g}, {summary[f'{main}_max']:.6g}]{unit}, "
            f"largest at {summary['argmax']}"
        )
    if summary["out"] is not None:
        print(f"  written to {summary['out']}")
    if summary["export"] is not None:
        print(f"  exported to {summary['export']}")
