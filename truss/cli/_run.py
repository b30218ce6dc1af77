"""``vmtruss run``: the main job on a scene."""

from __future__ import annotations

import pathlib
import sys

from ..scenes import load_scene
from . import print_json
from ._args import add_json
from ._paths import add_out


def register(subparsers) -> None:
    """Add the ``run`` sub-command."""
    p = subparsers.add_parser(
        "run",
        help="run the main job on a scene (default: the shipped default scene)",
        description="Run every enabled section of a scene (statics, critical rate and "
        "amplification curves of the truss; the critical parabolic-cylinder equation; the "
        "truss-versus-rod check) and write figures, tables, report.md and summary.json to a "
        "results folder, which is printed at the end.",
    )
    p.add_argument(
        "scene",
        nargs="?",
        default="default",
        help="a shipped scene name or the path of a TOML scene file (default: the shipped "
        "scene 'default')",
    )
    add_out(
        p,
        "results folder (default: results/<scene name> in the current directory)",
        type=pathlib.Path,
    )
    p.add_argument("--quiet", action="store_true", help="print only the results folder")
    add_json(p, "print the summary (summary.json, with the engine's choices) instead of the folder")
    p.set_defaults(func=_main)


def _main(args) -> int:
    """Run the scene and print the results folder (or the summary)."""
    # truss.job renders figures: it loads matplotlib, so only when the command runs
    from ..job import run_scene

    scene = load_scene(args.scene)
    outdir = args.out if args.out is not None else pathlib.Path("results") / scene.name

    def progress(name):
        if not (args.quiet or args.json):
            print(f"vmtruss run: {name} ...", file=sys.stderr, flush=True)

    summary = run_scene(scene, outdir, progress=progress)
    if args.json:
        print_json({**summary, "results": str(pathlib.Path(outdir).resolve())})
        return 0
    if not args.quiet:
        for name, sec in summary["sections"].items():
            print(f"vmtruss run: {name} done in {sec['seconds']:.1f} s", file=sys.stderr)
    print(pathlib.Path(outdir).resolve())
    return 0
