"""The main job: run every enabled section of a scene and write one results folder.

Each section (:data:`truss.sections.SECTIONS`) was validated when the scene was loaded; here
it computes its study, which returns data, rendered by :mod:`truss.report` (figures, CSV
tables, its part of ``report.md``).

The folder is built under a temporary name beside the target and renamed into place only when
every section has succeeded, so a failed or interrupted run never leaves a half-written folder.
An existing folder is replaced only if an earlier ``vmtruss run`` wrote it (it holds a
``summary.json`` whose ``generator`` is ``vmtruss``).

Replacing is safe against SIGKILL at any moment: the new folder is built in
``.NAME.partial-<pid>-XXXX``; the old one is renamed aside to ``.NAME.old-<pid>-<ns>``, the new
one renamed in, and only then is the old one deleted. The target therefore always holds the old
or the new complete results, except between the two renames, where the old results are the
``.old`` folder. Every run first repairs what a killed run left beside its target: a lone
``.old`` folder (target missing) is renamed back, and ``.partial``/``.old`` folders of processes
that no longer exist are deleted. Nothing else beside the target is touched.
"""

from __future__ import annotations

import functools
import glob
import json
import os
import pathlib
import re
import shutil
import tempfile
import time

from . import report
from ._version import __version__
from .processes import pid_alive
from .report import markdown
from .scenes import Scene
from .sections import SECTIONS, Context
from .validation import ParameterError

__all__ = ["run_scene", "run_section"]

_GENERATOR = "vmtruss"


def _ours(folder: pathlib.Path) -> bool:
    """Whether ``folder`` holds the complete results of a ``vmtruss run``."""
    try:
        return json.loads((folder / "summary.json").read_text())["generator"] == _GENERATOR
    except (OSError, ValueError, KeyError, TypeError):
        return False


def _leftovers(outdir: pathlib.Path, kind: str) -> list[tuple[pathlib.Path, int]]:
    """The ``.NAME.<kind>-<pid>-...`` folders beside ``outdir`` with their pids, oldest first."""
    pattern = re.compile(rf"\.{re.escape(outdir.name)}\.{kind}-(\d+)-[A-Za-z0-9_]+\Z")
    found = []
    for path in glob.glob(glob.escape(str(outdir.parent / f".{outdir.name}.{kind}-")) + "*"):
        path = pathlib.Path(path)
        m = pattern.match(path.name)
        if m is not None and path.is_dir() and not path.is_symlink():
            found.append((path, int(m.group(1))))
    # the last part of an .old name is its time in ns: sort by it, then by name
    return sorted(found, key=lambda item: (_stamp(item[0].name), item[0].name))


def _stamp(name: str) -> int:
    tail = name.rsplit("-", 1)[-1]
    return int(tail) if tail.isdigit() else 0


def _recover(outdir: pathlib.Path) -> None:
    """Repair what a killed run left beside ``outdir`` (see the module docstring)."""
    olds = [(p, pid) for p, pid in _leftovers(outdir, "old") if not pid_alive(pid)]
    if not os.path.lexists(outdir):
        # killed between "old aside" and "new in": the newest complete old folder is the target
        complete = [p for p, _ in olds if _ours(p)]
        if complete:
            os.rename(complete[-1], outdir)
    for path, _ in olds:
        if path.exists():
            shutil.rmtree(path, ignore_errors=True)
    for path, pid in _leftovers(outdir, "partial"):
        if not pid_alive(pid):
            shutil.rmtree(path, ignore_errors=True)


def _check_target(outdir: pathlib.Path) -> None:
    if not os.path.lexists(outdir):
        return
    if not _ours(outdir):
        raise ParameterError(
            f"output folder {outdir} exists and was not written by vmtruss run; "
            "choose another --out or remove it"
        )


def run_section(name: str, config: dict, context: Context, outdir: pathlib.Path) -> dict:
    """Compute and render one section of a scene into ``outdir``.

    Parameters
    ----------
    name : str
        A section of :data:`truss.sections.SECTIONS`.
    config : dict
        Its validated configuration (:attr:`truss.scenes.Scene.sections`, or the section's
        ``validate`` of a table).
    context : truss.sections.Context
        The scene's truss and accuracy targets (:attr:`truss.scenes.Scene.context`).
    outdir : path-like
        The folder to write the section's files to.

    Returns
    -------
    dict
        The section's JSON-able summary; ``files`` lists the files written; ``choices`` how
        each of its quantities was obtained (:class:`truss.engine.Choice`).
    """
    data = SECTIONS[name].study(config, context)
    result = report.write_section(name, data, outdir)
    result["choices"] = [{"section": name, **c.as_dict()} for c in getattr(data, "choices", ())]
    return result


def run_scene(scene: Scene, outdir: str | os.PathLike, *, progress=None) -> dict:
    """Run the scene's enabled sections and write their results to ``outdir``.

    Parameters
    ----------
    scene : Scene
        A validated scene (:func:`truss.scenes.load_scene`).
    outdir : path-like
        The results folder to create (or replace, if an earlier run wrote it).
    progress : callable, optional
        Called as ``progress(section_name, event, value)``: event ``"start"`` (value None)
        before the section starts, ``"step"`` (value ``(done, total)``) as the section reports
        its steps (:meth:`truss.sections.Context.step`), and ``"done"`` (value: its wall time in
        seconds) when it has ended.

    Returns
    -------
    dict
        The summary written to ``outdir/summary.json``.
    """
    outdir = pathlib.Path(outdir).resolve()
    prepare_target(outdir)
    prefix = f".{outdir.name}.partial-{os.getpid()}-"
    try:
        work = pathlib.Path(tempfile.mkdtemp(prefix=prefix, dir=outdir.parent))
    except OSError as exc:
        raise ParameterError(
            f"cannot write the results folder {outdir}: {exc.strerror or exc}"
        ) from None
    try:
        summary = _summary_head(scene)
        for name, config in scene.sections.items():
            context = scene.context
            if progress is not None:
                progress(name, "start", None)
                context = context.with_progress(functools.partial(_step, progress, name))
            start = time.perf_counter()
            result = run_section(name, config, context, work)
            elapsed = time.perf_counter() - start
            if progress is not None:
                progress(name, "done", elapsed)
            summary["choices"] += result.pop("choices")
            summary["sections"][name] = {"seconds": round(elapsed, 3), **result}
        lines = markdown.to_markdown(markdown.report_blocks(summary))
        (work / "report.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
        markdown.write_html(work / "report.html", summary)
        (work / "summary.json").write_text(
            json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8"
        )
        _move_into_place(work, outdir)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    return summary


def _step(progress, name: str, done: int, total: int) -> None:
    progress(name, "step", (done, total))


def prepare_target(outdir: str | os.PathLike) -> pathlib.Path:
    """Check, before any computation, that ``outdir`` can be written by :func:`run_scene`.

    Repairs what a killed run left beside it, refuses a target that exists and was not written
    by ``vmtruss run``, and creates its parent folder. Raises :class:`ParameterError` with one
    line naming the folder otherwise. Returns the resolved target.
    """
    outdir = pathlib.Path(outdir).resolve()
    parent = outdir.parent
    if parent.is_dir():
        _recover(outdir)
    _check_target(outdir)
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        if isinstance(exc, (FileExistsError, NotADirectoryError)):
            reason = "a part of its path is a file, not a folder"
        raise ParameterError(
            f"cannot create the parent folder of the results folder {outdir}: {reason}"
        ) from None
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ParameterError(f"cannot write the results folder {outdir}: {parent} is not writable")
    return outdir


def _move_into_place(work: pathlib.Path, outdir: pathlib.Path) -> None:
    """Rename the finished ``work`` folder to ``outdir``, replacing an old one atomically."""
    if not os.path.lexists(outdir):
        os.rename(work, outdir)
        return
    old = outdir.parent / f".{outdir.name}.old-{os.getpid()}-{time.time_ns()}"
    os.rename(outdir, old)
    try:
        os.rename(work, outdir)
    except BaseException:
        os.rename(old, outdir)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _summary_head(scene: Scene) -> dict:
    return {
        "generator": _GENERATOR,
        "version": __version__,
        "scene": scene.name,
        "description": scene.description,
        "source": str(scene.source) if scene.source else None,
        "model": scene.model,
        "accuracy": scene.accuracy.as_dict(),
        "choices": [],
        "sections": {},
    }
