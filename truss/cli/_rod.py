"""``vmtruss rod``: one arch experiment with the discrete-elastic-rod solver."""

from __future__ import annotations

import sys
import warnings

from . import print_json
from ._args import UserError, add_json
from ._rod_options import add_rod_options

__all__ = ["register"]


def register(subparsers) -> None:
    """Add the ``rod`` sub-command."""
    p = subparsers.add_parser(
        "rod",
        help="run one snapping-arch experiment with the discrete-elastic-rod solver",
        description="Prepare the inverted state of the clamped arch at mu0 and unload it at a "
        "constant |dmu/dt| (per t*, t* = 0.108 L^2 sqrt(rhoA/B)) through snap-through. Times are "
        "in units of t*, angles in rad, the body force in B/L^3. Prints theta_max, theta_osc, the "
        "amplification theta_max/theta_osc, the growth theta_max/delta_alpha and the snap mu.",
    )
    add_rod_options(p)
    add_json(p)
    p.set_defaults(func=_main)


def _main(args) -> int:
    """Run the experiment and print its summary."""
    from ..rod import ArchSpec, Protocol, RodSolverError, RodWarning, run  # lazy: mpmath

    arch = ArchSpec(
        alpha=args.alpha, dalpha=args.dalpha, n_nodes=args.nodes, extensibility=args.extensibility
    )
    proto = Protocol(
        mu0=args.mu0,
        rate=args.rate,
        loading=args.loading,
        t_ramp=args.t_ramp,
        t_hold=args.t_hold,
        force=args.force,
        force_start=args.force_start,
        force_duration=args.force_duration,
        damping=args.damping,
        scheme=args.scheme,
        dt=args.dt,
        window=args.window,
    )
    try:
        with warnings.catch_warnings():  # printed below, one line each
            warnings.simplefilter("ignore", RodWarning)
            res = run(arch, proto, accuracy=args.accuracy, mesh_error=bool(args.mesh_error))
    except RodSolverError as exc:
        raise UserError(str(exc)) from None
    for w in res.warnings:
        print(f"warning: {w}", file=sys.stderr)
    s = res.summary()
    if args.json:
        print_json(s)
        return 0
    print(
        f"rod arch: alpha = {arch.alpha:g} rad, dalpha = {arch.dalpha:g}, {arch.n_nodes} nodes, "
        f"|dmu/dt| = {proto.rate:g} per t*, {proto.loading} loading"
    )
    err = (s.get("errors") or {}).get("total", {})
    low = (s.get("errors") or {}).get("total_is_lower_bound", {})
    units = {"theta_max": "rad", "theta_osc": "rad", "t_snap": "t*", "antisymmetric_period": "t*"}
    keys = ("theta_max", "theta_osc", "amplification", "growth", "mu_snap", "t_snap")
    for k in (*keys, "antisymmetric_period"):
        v = s[k]
        e = err.get(k)
        u = f" {units[k]}" if k in units else ""
        tail = "" if e is None else f" ± {e:.2g}{u}" + (" (lower bound)" if low.get(k) else "")
        if k == "amplification" and v is None:
            tail = f" ({s['amplification_note']})"
        print(f"  {k:20s} {'-' if v is None else format(v, '.6g') + u}{tail}")
    if "errors" in s:
        e = s["errors"]
        met = {True: "met", False: "NOT met", None: "-"}[e["met"]]
        print(
            f"  errors: time-step + mesh estimates; dt = {e['dt']:.3g} t*, requested accuracy "
            f"{e['accuracy'] if e['accuracy'] is not None else '-'} ({met})"
        )
        for part, why in e["unknown"].items():
            print(f"  {part}: {why}")
    return 0
