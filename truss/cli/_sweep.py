"""``vmtruss sweep``: a grid of unloading experiments (rate × δα̂ × amplitude × phase), truss or
rod, locally or on Dask, in memory, into a NetCDF file or into a resumable zarr store."""

from __future__ import annotations

import argparse

from . import print_json
from ._args import (
    add_experiment_file,
    add_start_options,
    add_time_unit,
    add_tolerances,
    add_truss_parameters,
    experiment_from_args,
    finite,
    in_range,
    int_in_range,
    positive,
)
from ._simulate import add_no_error_estimate, window_end_warning

_GRID_HELP = "a list 'a,b,c', a range 'lo:hi:n' or a log range 'lo:hi:n:log'"
_NETCDF_SUFFIXES = (".nc", ".nc4", ".h5")
_ZARR_SUFFIX = ".zarr"
#: Truss options that have no meaning for the rod (dest, option).
_TRUSS_ONLY = (
    ("psi_a0", "--psi-a0"),
    ("protocol", "--protocol"),
    ("t_ramp", "--t-ramp"),
    ("beta", "--beta"),
    ("l0c", "--l0c"),
    ("t_osc", "--t-osc"),
    ("time_unit", "--time-unit"),
    ("rtol", "--rtol"),
    ("atol", "--atol"),
    ("method", "--method"),
    ("experiment", "--experiment"),
)
_ROD_ONLY = (
    ("force", "--force"),
    ("nodes", "--nodes"),
    ("extensibility", "--extensibility"),
    ("dt", "--dt"),
    ("accuracy", "--accuracy"),
    ("mesh_error", "--mesh-error"),
)


def _grid(name):
    """The argparse type of a grid option: a validated specification, built only after the
    size budget is checked (:func:`_check_size`)."""

    def convert(text):
        from ..sweeps._grid import grid_spec
        from ..validation import ParameterError

        try:
            return grid_spec(text, name)
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = name
    return convert


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="run a grid of unloading experiments (truss or rod; local or Dask; resumable)",
        description="Run the unloading experiment of `vmtruss simulate` (or, with --model rod, "
        "of `vmtruss rod`) on the grid --rates x --dalpha x (--gamma | --psi-a0 | --force) x "
        "phases. --out STORE.zarr writes a resumable zarr store block by block (rerun the same "
        "command to complete an interrupted sweep; nothing done is computed again, and a done "
        "block whose data fail their checksum is computed again); --out FILE.nc writes NetCDF "
        "at the end. --scheduler local:N or tcp://HOST:PORT runs the blocks on Dask. Stores, "
        'NetCDF and Dask need the optional libraries of pip install "vmtruss[sweeps]". A sweep '
        "of more points than --max-points is refused before anything is allocated. Truss rates "
        "and times are in --time-unit: 't_osc' (the paper's t~ = t^/t_osc, default) or "
        "'natural' (t^ = alpha sqrt(k/m) t); rod rates per t*; phases in radians. Grids are "
        f"{_GRID_HELP}.",
    )
    _add_grid_options(p)
    add_start_options(p)
    _add_model_options(p)
    add_truss_parameters(p)
    add_time_unit(p, "--rates, --t-ramp and output times (truss)")
    add_tolerances(p)
    _add_rod_options(p)
    _add_run_options(p)
    _add_output_options(p)
    p.set_defaults(func=_main)


def _add_grid_options(p) -> None:
    p.add_argument(
        "--rates",
        type=_grid("--rates"),
        required=True,
        help=f"unloading rates |dmu/dt| > 0 per --time-unit (rod: per t*): {_GRID_HELP}",
    )
    p.add_argument(
        "--dalpha",
        type=_grid("--dalpha"),
        default=None,
        help="imperfections dalpha = delta alpha/alpha (default 0.001; rod: 0)",
    )
    p.add_argument(
        "--gamma",
        type=_grid("--gamma"),
        default=None,
        help="gamma = psi_A^0/dalpha >= 0 (default 0; exclusive with --psi-a0); rod: the "
        "pulse's free oscillation theta/(alpha dalpha), exclusive with --force",
    )
    p.add_argument(
        "--psi-a0",
        type=_grid("--psi-a0"),
        default=None,
        help="precursor amplitudes psi_A^0 >= 0 instead of --gamma (truss)",
    )
    p.add_argument(
        "--force",
        type=_grid("--force"),
        default=None,
        help="rod: body force (B/L^3) of the precursor pulse, half an antisymmetric period at "
        "mu0 (default 0: no precursor); the measured gamma = theta_osc/delta alpha is reported",
    )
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


def _add_model_options(p) -> None:
    from ..codegen import MODELS
    from ..dynamics import WINDOWS

    p.add_argument(
        "--model",
        choices=(*MODELS, "rod"),
        default=None,
        help="truss model level (default linear: the paper's dyn1B/dyn2B) or 'rod' (the "
        "discrete elastic rod of `vmtruss rod`)",
    )
    p.add_argument(
        "--alpha",
        type=in_range("--alpha", 0, 1, lo_open=True, hi_open=True),
        default=None,
        help="clamp angle alpha in radians (truss: exact model only; rod: default 0.1)",
    )
    p.add_argument(
        "--window",
        choices=(*WINDOWS, "snap"),
        default=None,
        help="window of the maximum (truss default first-stroke, see `vmtruss simulate`; rod "
        "default snap: to the end of the snap motion; 'snap' is the rod's only)",
    )


def _add_rod_options(p) -> None:
    p.add_argument(
        "--method",
        choices=("fast", "reference"),
        default=None,
        help="truss: compiled C++ threads (default) or the SciPy reference in processes",
    )
    p.add_argument(
        "--nodes",
        type=int_in_range("--nodes", 5, 100001),
        default=None,
        help="rod: odd number of nodes (default 101)",
    )
    p.add_argument(
        "--extensibility",
        type=positive("--extensibility"),
        default=None,
        help="rod: B/(EA L^2) (default 1e-7)",
    )
    p.add_argument(
        "--dt", type=finite("--dt"), default=None, help="rod: time step (t*; default 0.005)"
    )
    p.add_argument(
        "--accuracy",
        type=in_range("--accuracy", 0, 0.5, lo_open=True),
        default=None,
        help="rod: the rod's error control, step doubling until the estimated relative error of "
        "theta_max is at most this (the values and <name>_error are then the rod's)",
    )
    p.add_argument(
        "--mesh-error",
        action="store_const",
        const=True,
        default=None,
        help="rod: add the rod's Richardson estimate of the mesh error (needs --nodes >= 41)",
    )


def _add_run_options(p) -> None:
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


def _add_output_options(p) -> None:
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_no_error_estimate(p)
    p.add_argument(
        "--out",
        default=None,
        metavar="STORE.zarr|FILE.nc",
        help="a zarr store (folder ending in .zarr: written block by block, resumable; an "
        "existing store must hold the same sweep) or a NetCDF file (ending in .nc, written "
        "atomically at the end); its folder must exist (checked before the sweep starts)",
    )
    p.add_argument(
        "--export",
        default=None,
        metavar="FILE.nc",
        help="also write the finished sweep to this NetCDF file (atomically)",
    )
    add_experiment_file(p)
    p.add_argument("--json", action="store_true", help="print a one-object JSON summary")


def _finite_or_none(x):
    import math

    x = float(x)
    return x if math.isfinite(x) else None


def _check_folder(text: str, option: str) -> None:
    import os
    import pathlib

    from ._args import UserError

    parent = pathlib.Path(text).parent
    parent = parent if str(parent) else pathlib.Path(".")
    if not parent.exists():
        raise UserError(f"{option} {text!r}: the folder {str(parent)!r} does not exist")
    if not parent.is_dir():
        raise UserError(f"{option} {text!r}: {str(parent)!r} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UserError(f"{option} {text!r}: the folder {str(parent)!r} is not writable")


def check_out_file(out, option: str = "--out", *, zarr_ok: bool = True) -> str:
    """Check, before any computation, that ``out`` names a NetCDF file or (``zarr_ok``) a zarr
    store that can be written: the right suffix, in an existing writable folder; a NetCDF file
    must not be a directory, a store must be a folder if it exists. Returns ``"netcdf"`` or
    ``"zarr"``."""
    import pathlib

    from ._args import UserError

    text = str(out).rstrip("/")
    path = pathlib.Path(text)
    if zarr_ok and text.endswith(_ZARR_SUFFIX):
        if path.exists() and not path.is_dir():
            raise UserError(f"{option} {text!r} exists and is not a zarr store (a folder)")
        _check_folder(text, option)
        return "zarr"
    if not text.endswith(_NETCDF_SUFFIXES):
        forms = "a zarr store ending in .zarr or " if zarr_ok else ""
        raise UserError(f"{option} must name {forms}a NetCDF file ending in .nc (got {text!r})")
    if path.is_dir():
        raise UserError(
            f"{option} {text!r} is a directory; name a file in it, e.g. {text}/sweep.nc"
        )
    _check_folder(text, option)
    return "netcdf"


def _check_model_options(args, rod: bool) -> None:
    from ._args import UserError

    wrong = _TRUSS_ONLY if rod else _ROD_ONLY
    for dest, option in wrong:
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
    from ..sweeps._executors import parse_scheduler
    from ..sweeps._extras import require_dask, require_netcdf, require_store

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
    from ..sweeps._budget import check_size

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
    """The sweep definition of the command line."""
    from ..sweeps import SWEEP_DEFAULTS, phase_grid, rod_definition, truss_definition

    phases = phase_grid(args.nphase)
    if args.model == "rod":
        return _rod_definition(args, phases, rod_definition)
    if args.gamma is not None and args.psi_a0 is not None:
        from ._args import UserError

        raise UserError("give --gamma or --psi-a0, not both")
    exp = experiment_from_args(args, SWEEP_DEFAULTS, skip=("dalpha", "psi_a0", "phase"))
    no_amplitude = args.gamma is None and args.psi_a0 is None
    dalpha = args.dalpha
    if dalpha is None and args.experiment is None:
        dalpha = 1e-3  # the sweep's default imperfection
    return exp, truss_definition(
        exp,
        args.rates,
        phases,
        dalpha,
        0.0 if no_amplitude else args.gamma,
        args.psi_a0,
        {},
        args.max_points,
    )


def _rod_definition(args, phases, rod_definition):
    from ..rod import ArchSpec, Protocol
    from ..validation import ParameterError

    arch_kw = {"alpha": args.alpha, "n_nodes": args.nodes, "extensibility": args.extensibility}
    proto_kw = {"mu0": args.mu0, "dt": args.dt, "window": args.window or "snap"}
    arch_kw = {k: v for k, v in arch_kw.items() if v is not None}
    proto_kw = {k: v for k, v in proto_kw.items() if v is not None}
    try:
        arch = ArchSpec(**arch_kw)
        proto = Protocol(rate=float(args.rates[0]), **proto_kw)
    except ParameterError as exc:
        msg = str(exc)
        for field, option in (
            ("n_nodes", "--nodes"),
            ("alpha", "--alpha"),
            ("extensibility", "--extensibility"),
            ("mu0", "--mu0"),
            ("dt", "--dt"),
            ("rate", "--rates"),
        ):
            if msg.startswith(field):
                msg = option + msg[len(field) :]
                break
        raise ParameterError(msg) from None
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
        msg = str(exc).replace("sweep force instead", "use --force instead")
        for field, option in (
            ("gamma", "--gamma"),
            ("force", "--force"),
            ("rate", "--rates"),
            ("accuracy", "--accuracy"),
        ):
            if msg.startswith(field):
                msg = option + msg[len(field) :]
                break
        raise ParameterError(msg) from None
    return None, d


def _progress(args) -> bool:
    import sys

    if args.no_progress:
        return False
    return not args.json or sys.stderr.isatty()


def _main(args) -> int:
    import sys

    from ..sweeps import as_executor, export_netcdf, phase_envelope, run_sweep
    from ._args import UserError

    rod = args.model == "rod"
    _check_model_options(args, rod)
    kind = None if args.out is None else check_out_file(args.out)
    if args.export is not None:
        check_out_file(args.export, "--export", zarr_ok=False)
    _check_extras(args, kind)  # before anything starts
    _check_size(args, rod)  # before any grid is built
    _build_grids(args)
    exp, d = _definition(args)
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
            max_points=args.max_points,
        )
    except OSError as exc:  # the folder vanished or the disk is full meanwhile
        raise UserError(f"cannot write --out {args.out!r}: {exc.strerror or exc}") from None
    finally:
        executor.close()
    ds = run.dataset()
    env = phase_envelope(ds) if args.envelope and not rod else None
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


def _summary(args, d, exp, ds, run, env) -> dict:
    import json

    import numpy as np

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
    main = "theta_max" if rod else "max_abs_psi_a"
    what = "rod" if rod else summary["method"]
    print(
        f"vmtruss sweep: {summary['n_cases']} experiments ({what}) in {summary['seconds']:.3g} s "
        f"on {summary['executor']['executor']}: computed {summary['computed']}, reused "
        f"{summary['reused']}, failed {summary['failed']}; dims {summary['dims']}"
    )
    if summary["recomputed"]:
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
