"""``vmtruss run``: the main job on a scene."""

from __future__ import annotations

import pathlib
import sys

from tqdm import tqdm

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
        "results folder, which is printed at the end. Each section is reported on stderr as it "
        "starts and ends.",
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


class SectionProgress:
    """The ``progress`` callback of :func:`truss.job.run_scene` for the command line: one line
    on ``stream`` as each section starts (``vmtruss run: section statics ...``) and as it ends
    (``vmtruss run: section statics ... done in 1.2 s``), and a tqdm bar in between for a
    section that reports its progress.

    Parameters
    ----------
    stream : file
        Where to write (stderr: stdout holds only the results folder or the JSON summary).
    """

    def __init__(self, stream):
        self.stream = stream
        self.bar = None

    def __call__(self, name: str, event: str, value=None) -> None:
        if event == "start":
            self._line(f"section {name} ...")
        elif event == "step":
            done, total = value
            if self.bar is None:
                self.bar = tqdm(total=total, desc=f"section {name}", file=self.stream, leave=False)
            self.bar.total = total
            self.bar.update(done - self.bar.n)
        elif event == "done":
            self._close_bar()
            self._line(f"section {name} ... done in {value:.1f} s")

    def _line(self, text: str) -> None:
        print(f"vmtruss run: {text}", file=self.stream, flush=True)

    def _close_bar(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def close(self) -> None:
        """Remove a bar left by a section that failed."""
        self._close_bar()


def _shows_progress(args) -> bool:
    """Progress on stderr, unless --quiet, or --json with stderr not a terminal."""
    return not (args.quiet or (args.json and not sys.stderr.isatty()))


def _main(args) -> int:
    """Run the scene and print the results folder (or the summary)."""
    # truss.job renders figures: it loads matplotlib, so only when the command runs
    from ..job import run_scene  # lazy: the report loads matplotlib

    scene = load_scene(args.scene)
    outdir = args.out if args.out is not None else pathlib.Path("results") / scene.name
    progress = SectionProgress(sys.stderr) if _shows_progress(args) else None
    try:
        summary = run_scene(scene, outdir, progress=progress)
    finally:
        if progress is not None:
            progress.close()
    if args.json:
        print_json({**summary, "results": str(pathlib.Path(outdir).resolve())})
        return 0
    print(pathlib.Path(outdir).resolve())
    return 0
