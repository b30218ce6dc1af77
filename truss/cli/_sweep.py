"""``vmtruss sweep``: a grid of unloading experiments (rate × δα̂ × γ or ψ_A⁰ × phase)."""

from __future__ import annotations

import argparse

from . import print_json
from ._args import (
    add_experiment_file,
    add_model_options,
    add_start_options,
    add_time_unit,
    add_tolerances,
    add_truss_parameters,
    experiment_from_args,
    int_in_range,
)
from ._simulate import add_no_error_estimate, window_end_warning

_GRID_HELP = "a list 'a,b,c', a range 'lo:hi:n' or a log range 'lo:hi:n:log'"


def _grid(name):
    def convert(text):
        from ..sweeps import parse_grid
        from ..validation import ParameterError

        try:
            return parse_grid(text, name)
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = name
    return convert


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="run a grid of unloading experiments and save it to NetCDF",
        description="Run the unloading experiment of `vmtruss simulate` on the grid "
        "--rates x --dalpha x (--gamma | --psi-a0) x phases, on the local cores, and save the "
        "labelled results (xarray) to --out as NetCDF. Rates and times are in --time-unit: "
        "'t_osc' (the paper's t~ = t^/t_osc, default) or 'natural' (t^ = alpha sqrt(k/m) t); "
        f"phases in radians. Grids are {_GRID_HELP}.",
    )
    p.add_argument(
        "--rates",
        type=_grid("--rates"),
        required=True,
        help=f"unloading rates |dmu/dt| > 0 per --time-unit: {_GRID_HELP}",
    )
    p.add_argument(
        "--dalpha",
        type=_grid("--dalpha"),
        default=None,
        help="imperfections dalpha = delta alpha/alpha (default 0.001)",
    )
    p.add_argument(
        "--gamma",
        type=_grid("--gamma"),
        default=None,
        help="gamma = psi_A^0/dalpha >= 0 (default 0; exclusive with --psi-a0)",
    )
    p.add_argument(
        "--psi-a0",
        type=_grid("--psi-a0"),
        default=None,
        help="precursor amplitudes psi_A^0 >= 0 instead of --gamma",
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
        help="also report/save the phase envelope (max over phases)",
    )
    add_start_options(p)
    add_model_options(p)
    add_truss_parameters(p)
    add_time_unit(p, "--rates, --t-ramp and output times")
    add_tolerances(p)
    p.add_argument(
        "--method",
        choices=("fast", "reference"),
        default=None,
        help="compiled C++ threads (default) or the SciPy reference in processes",
    )
    p.add_argument(
        "--workers",
        type=int_in_range("--workers", 1, 1024),
        default=None,
        help="threads/processes (default: all local cores)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_no_error_estimate(p)
    p.add_argument(
        "--out",
        default=None,
        metavar="FILE.nc",
        help="write the dataset to this NetCDF file (atomically; its folder must exist; checked "
        "before the sweep starts)",
    )
    add_experiment_file(p)
    p.add_argument("--json", action="store_true", help="print a one-object JSON summary")
    p.set_defaults(func=_main)


def _finite_or_none(x):
    import math

    x = float(x)
    return x if math.isfinite(x) else None


_NETCDF_SUFFIXES = (".nc", ".nc4", ".h5")


def check_out_file(out) -> None:
    """Check, before any computation, that ``--out`` names a NetCDF file that can be written:
    the right suffix, not an existing directory, in an existing writable folder."""
    import os
    import pathlib

    from ._args import UserError

    text = str(out)
    if not text.endswith(_NETCDF_SUFFIXES):
        raise UserError(f"--out must name a NetCDF file ending in .nc (got {text!r})")
    path = pathlib.Path(text)
    if path.is_dir():
        raise UserError(f"--out {text!r} is a directory; name a file in it, e.g. {text}/sweep.nc")
    parent = path.parent if str(path.parent) else pathlib.Path(".")
    if not parent.exists():
        raise UserError(f"--out {text!r}: the folder {str(parent)!r} does not exist")
    if not parent.is_dir():
        raise UserError(f"--out {text!r}: {str(parent)!r} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UserError(f"--out {text!r}: the folder {str(parent)!r} is not writable")


def _sweep(sweep, phase_grid, exp, args):
    no_amplitude = args.gamma is None and args.psi_a0 is None
    dalpha = args.dalpha
    if dalpha is None and args.experiment is None:
        dalpha = 1e-3  # the sweep's default imperfection
    return sweep(
        exp,
        rate=args.rates,
        phase=phase_grid(args.nphase),
        dalpha=dalpha,
        gamma=0.0 if no_amplitude else args.gamma,
        psi_a0=args.psi_a0,
        n_workers=args.workers,
        progress=not args.no_progress and not args.json,
    )


def _main(args) -> int:
    import sys
    import time

    import numpy as np

    from ..sweeps import SWEEP_DEFAULTS, phase_envelope, phase_grid, save_netcdf, sweep
    from ._args import UserError

    if args.gamma is not None and args.psi_a0 is not None:
        raise UserError("give --gamma or --psi-a0, not both")
    if args.out is not None:
        check_out_file(args.out)
    exp = experiment_from_args(args, SWEEP_DEFAULTS, skip=("dalpha", "psi_a0", "phase"))
    t0 = time.perf_counter()
    try:
        ds = _sweep(sweep, phase_grid, exp, args)
    except RuntimeError as exc:  # an experiment that cannot be integrated: one line, exit 2
        raise UserError(str(exc)) from None
    elapsed = time.perf_counter() - t0
    env = phase_envelope(ds) if args.envelope else None
    if args.out is not None:
        to_save = ds
        if env is not None:
            to_save = ds.assign(
                envelope_max_abs_psi_a=env["max_abs_psi_a"], envelope_best_phase=env["best_phase"]
            )
        try:
            save_netcdf(to_save, args.out)
        except OSError as exc:  # e.g. the folder vanished or the disk is full meanwhile
            raise UserError(f"cannot write --out {args.out!r}: {exc.strerror or exc}") from None
    vmax = ds["max_abs_psi_a"]
    k = np.unravel_index(int(np.argmax(vmax.values)), vmax.shape)
    best = {d: float(ds[d].values[i]) for d, i in zip(vmax.dims, k, strict=True)}
    summary = {
        "n_cases": int(ds.attrs["n_cases"]),
        "dims": {d: int(n) for d, n in ds.sizes.items()},
        "method": exp.method,
        "model": exp.model,
        "protocol": exp.protocol,
        "time_unit": exp.time_unit,
        "rate_unit": f"1/{'t_osc' if exp.time_unit == 't_osc' else 'natural time'}",
        "window": exp.window if isinstance(exp.window, str) else list(exp.window),
        "max_abs_psi_a_max": float(vmax.max()),
        "max_abs_psi_a_min": float(vmax.min()),
        "argmax": best,
        "wall_time_s": elapsed,
        "out": str(args.out) if args.out is not None else None,
        "experiment": exp.as_dict(),
    }
    n_end = int(ds["at_window_end"].sum())
    summary["n_at_window_end"] = n_end
    if "max_abs_psi_a_error" in ds:
        summary["max_abs_psi_a_error_max"] = _finite_or_none(ds["max_abs_psi_a_error"].max())
    if "growth" in ds:
        summary["growth_max"] = _finite_or_none(ds["growth"].max())
    if "amplification" in ds:
        summary["amplification_max"] = _finite_or_none(ds["amplification"].max())
    if n_end:
        what = f"max|psi_A| of {n_end} of the {summary['n_cases']} experiments"
        print(window_end_warning(what, summary["window"]), file=sys.stderr)
    if env is not None:
        summary["envelope_max_abs_psi_a"] = [float(v) for v in env["max_abs_psi_a"].values.ravel()]
    if args.json:
        print_json(summary)
    else:
        print(
            f"vmtruss sweep: {summary['n_cases']} experiments ({exp.method}) in "
            f"{elapsed:.3g} s; dims {summary['dims']}"
        )
        print(
            f"  max|psi_A| in [{summary['max_abs_psi_a_min']:.6g}, "
            f"{summary['max_abs_psi_a_max']:.6g}], largest at {best}"
        )
        if args.out is not None:
            print(f"  written to {args.out}")
    return 0
