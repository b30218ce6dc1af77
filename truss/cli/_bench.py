"""``vmtruss bench``: work-precision (time per run against error) of every computational path."""

from __future__ import annotations

import sys

from ..files import provenance
from ..measurement import PATHS, measure_work_precision
from . import print_json
from ._args import add_json, comma_list
from ._paths import check_file


def register(subparsers) -> None:
    """Add the ``bench`` sub-command."""
    p = subparsers.add_parser(
        "bench",
        help="measure time per run against error for every path (work-precision)",
        description="Measure work-precision for every computational path: SciPy's RK45, "
        "DOP853, LSODA and Radau on the generated right-hand side, the compiled core, the "
        "asymptotic closed forms against precision and against the ODE, and the rod solver "
        "over nodes and time step; each against a converged reference, medians over repeats, "
        "side by side in one run. Prints a table (or --json rows) and can write log-log plots.",
    )
    p.add_argument("--quick", action="store_true", help="a reduced set (a few minutes)")
    p.add_argument(
        "--paths",
        type=comma_list("--paths", PATHS, what="paths"),
        default=None,
        help=f"comma-separated paths to measure (default: all): {', '.join(PATHS)}",
    )
    add_json(p, "print {'rows': [...]} as JSON")
    p.add_argument(
        "--plot",
        default=None,
        metavar="FILE.png",
        help="write the log-log plot to this PNG file (or another image format matplotlib "
        "writes: .pdf, .svg, ...; checked before anything is measured)",
    )
    p.set_defaults(func=_main)


def _main(args) -> int:
    """Measure the rows (checking --plot first), write the plot and print the table."""
    plot = None
    if args.plot is not None:
        from ..report.bench import figure_suffixes  # lazy: the report loads matplotlib

        suffixes = figure_suffixes()
        what = f"a figure file ending in {', '.join(suffixes)}"
        plot = check_file(args.plot, "--plot", suffixes, what)

    def progress(row):
        if not args.json:
            print(
                f"  {row.path:24s} {row.model:12s} tol={row.tolerance:8.1e}  "
                f"error={row.error:8.1e}  {row.seconds:9.2e} s",
                file=sys.stderr,
                flush=True,
            )

    rows = measure_work_precision(quick=args.quick, paths=args.paths, progress=progress)
    if plot is not None:
        from ..report.bench import work_precision_figure  # lazy: loads matplotlib

        work_precision_figure([r.as_dict() for r in rows], plot)
    if args.json:
        print_json({"rows": [r.as_dict() for r in rows], "provenance": provenance()})
        return 0
    print(f"{'path':24s} {'model':12s} {'tolerance':>10s} {'error':>10s} {'seconds':>10s}")
    for r in rows:
        nodes = f"  ({r.nodes} nodes)" if r.nodes else ""
        print(
            f"{r.path:24s} {r.model:12s} {r.tolerance:10.1e} {r.error:10.2e} "
            f"{r.seconds:10.3e}{nodes}"
        )
    return 0
