"""The main job: run every enabled section of a scene and write one results folder.

Each section is validated and computed by its package (``validate_scene_section`` and ``study``,
see :data:`truss.scenes.SECTION_PROVIDERS`), which returns data, and rendered by
:mod:`truss.report` (figures, CSV tables, its part of ``report.md``).

The folder is built under a temporary name beside the target and renamed into place only when
every section has succeeded, so a failed or interrupted run never leaves a half-written folder.
An existing folder is replaced only if an earlier ``vmtruss run`` wrote it (it holds a
``summary.json`` whose ``generator`` is ``vmtruss``).
"""

from __future__ import annotations

import importlib
import json
import os
import pathlib
import shutil
import tempfile
import time

from . import report
from .report import markdown
from .scenes import SECTION_PROVIDERS, Scene
from .validation import ParameterError

__all__ = ["run_scene", "run_section"]

_GENERATOR = "vmtruss"


def _check_target(outdir: pathlib.Path) -> None:
    if not outdir.exists():
        return
    marker = outdir / "summary.json"
    try:
        ours = json.loads(marker.read_text())["generator"] == _GENERATOR
    except (OSError, ValueError, KeyError, TypeError):
        ours = False
    if not ours:
        raise ParameterError(
            f"output folder {outdir} exists and was not written by vmtruss run; "
            "choose another --out or remove it"
        )


def run_section(name: str, table: dict, model: dict, outdir: pathlib.Path) -> dict:
    """Validate, compute and render one section of a scene into ``outdir``.

    Parameters
    ----------
    name : str
        A section of :data:`truss.scenes.SECTION_PROVIDERS`.
    table : dict
        Its scene table (without ``enabled``); missing keys take their defaults.
    model : dict
        The scene's validated ``[model]`` table (:attr:`truss.scenes.Scene.model`).
    outdir : path-like
        The folder to write the section's files to.

    Returns
    -------
    dict
        The section's JSON-able summary; ``files`` lists the files written.
    """
    package = importlib.import_module(SECTION_PROVIDERS[name])
    config = package.validate_scene_section(table, name)
    data = package.study(config, model)
    return report.write_section(name, data, outdir)


def run_scene(scene: Scene, outdir: str | os.PathLike, *, progress=None) -> dict:
    """Run the scene's enabled sections and write their results to ``outdir``.

    Parameters
    ----------
    scene : Scene
        A validated scene (:func:`truss.scenes.load_scene`).
    outdir : path-like
        The results folder to create (or replace, if an earlier run wrote it).
    progress : callable, optional
        Called as ``progress(section_name)`` before each section starts.

    Returns
    -------
    dict
        The summary written to ``outdir/summary.json``.
    """
    outdir = pathlib.Path(outdir).resolve()
    _check_target(outdir)
    outdir.parent.mkdir(parents=True, exist_ok=True)
    work = pathlib.Path(tempfile.mkdtemp(prefix=f".{outdir.name}.partial-", dir=outdir.parent))
    try:
        summary = _summary_head(scene)
        lines = markdown.report_header(scene.name, scene.description)
        for name, table in scene.sections.items():
            if progress is not None:
                progress(name)
            start = time.perf_counter()
            result = run_section(name, table, scene.model, work)
            elapsed = time.perf_counter() - start
            summary["sections"][name] = {"seconds": round(elapsed, 3), **result}
            lines += markdown.section_lines(name, result, elapsed)
        (work / "report.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
        (work / "summary.json").write_text(
            json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8"
        )
        if outdir.exists():
            shutil.rmtree(outdir)
        os.replace(work, outdir)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    return summary


def _summary_head(scene: Scene) -> dict:
    from . import __version__

    return {
        "generator": _GENERATOR,
        "version": __version__,
        "scene": scene.name,
        "description": scene.description,
        "source": str(scene.source) if scene.source else None,
        "model": scene.model,
        "sections": {},
    }
