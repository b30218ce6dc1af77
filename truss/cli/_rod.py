"""``vmtruss rod``: one arch experiment with the discrete-elastic-rod solver."""

from __future__ import annotations

from . import print_json
from ._args import UserError, finite, in_range, int_in_range, nonnegative, positive

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "rod",
        help="run one snapping-arch experiment with the discrete-elastic-rod solver",
        description="Prepare the inverted state of the clamped arch at mu0 and unload it at a "
        "constant |dmu/dt| (per t*, t* = 0.108 L^2 sqrt(rhoA/B)) through snap-through. Times are "
        "in units of t*, angles in rad, the body force in B/L^3. Prints theta_max, theta_osc, the "
        "amplification theta_max/theta_osc, the growth theta_max/delta_alpha and the snap mu.",
    )
    p.add_argument(
        "--alpha",
        type=in_range("--alpha", 0, 1.5707963, lo_open=True, hi_open=True),
        default=0.1,
        help="mean clamp angle (rad; default 0.1)",
    )
    p.add_argument(
        "--dalpha", type=finite("--dalpha"), default=0.0, help="imperfection δα/α (default 0)"
    )
    p.add_argument(
        "--nodes",
        type=int_in_range("--nodes", 5, 100001),
        default=101,
        help="odd number of nodes (default 101)",
    )
    p.add_argument(
        "--extensibility",
        type=positive("--extensibility"),
        default=1e-7,
        help="B/(EA L^2) (default 1e-7)",
    )
    p.add_argument(
        "--mu0", type=finite("--mu0"), default=0.35, help="initial end-shortening (default 0.35)"
    )
    p.add_argument(
        "--rate", type=positive("--rate"), default=0.1, help="|dmu/dt| per t* (default 0.1)"
    )
    p.add_argument(
        "--loading",
        choices=("symmetric", "one-end"),
        default="symmetric",
        help="both ends at half speed (default) or the right end only",
    )
    p.add_argument(
        "--t-ramp", type=nonnegative("--t-ramp"), default=0.0, help="smooth start over t_ramp (t*)"
    )
    p.add_argument(
        "--force",
        type=finite("--force"),
        default=0.0,
        help="horizontal body force per unit length (B/L^3) of the precursor pulse",
    )
    p.add_argument(
        "--force-start",
        type=nonnegative("--force-start"),
        default=0.0,
        help="start of the pulse (t*; default 0)",
    )
    p.add_argument(
        "--t-hold",
        type=nonnegative("--t-hold"),
        default=0.0,
        help="ends held at mu0 for this long before the unloading starts (t*; default 0; with a "
        "pulse, the hold after it sets the precursor's phase)",
    )
    p.add_argument(
        "--force-duration",
        type=nonnegative("--force-duration"),
        default=0.05,
        help="pulse duration (t*; default 0.05)",
    )
    p.add_argument(
        "--damping", type=nonnegative("--damping"), default=0.0, help="viscous damping rate (1/t*)"
    )
    p.add_argument("--scheme", choices=("newmark", "implicit-euler"), default="newmark")
    p.add_argument("--dt", type=finite("--dt"), default=0.005, help="time step (t*; default 0.005)")
    p.add_argument("--window", choices=("to-snap", "snap", "through-snap"), default="through-snap")
    p.add_argument(
        "--accuracy",
        type=in_range("--accuracy", 0, 0.5, lo_open=True),
        default=None,
        help="requested relative accuracy of theta_max in time, in (0, 0.5]: step doubling from "
        "--dt (Richardson estimate, at most 6 halvings); the estimate is printed",
    )
    p.add_argument(
        "--mesh-error",
        action="store_true",
        help="also estimate the mesh error (Richardson on half as many edges)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_main)


def _main(args) -> int:
    from ..rod import ArchSpec, Protocol, RodSolverError, RodWarning, run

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
    import sys
    import warnings

    try:
        with warnings.catch_warnings():  # printed below, one line each
            warnings.simplefilter("ignore", RodWarning)
            res = run(arch, proto, accuracy=args.accuracy, mesh_error=args.mesh_error)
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
