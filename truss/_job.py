"""The main job: run every enabled section of a scene and write one results folder.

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

from .validation import ParameterError
from .scenes import SECTION_PROVIDERS, Scene

__all__ = ["run_scene"]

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
    from . import __version__

    outdir = pathlib.Path(outdir).resolve()
    _check_target(outdir)
    outdir.parent.mkdir(parents=True, exist_ok=True)
    work = pathlib.Path(tempfile.mkdtemp(prefix=f".{outdir.name}.partial-", dir=outdir.parent))
    try:
        summary = {
            "generator": _GENERATOR,
            "version": __version__,
            "scene": scene.name,
            "description": scene.description,
            "source": str(scene.source) if scene.source else None,
            "model": scene.model,
            "sections": {},
        }
        report = [f"# vmtruss results: scene `{scene.name}`", "", scene.description, ""]
        for name, config in scene.sections.items():
            if progress is not None:
                progress(name)
            module = importlib.import_module(SECTION_PROVIDERS[name])
            start = time.perf_counter()
            result = module.write_report_section({**config, "model": scene.model}, work)
            elapsed = time.perf_counter() - start
            summary["sections"][name] = {"seconds": round(elapsed, 3), **result}
            report += _markdown_section(name, result, elapsed)
        (work / "report.md").write_text("\n".join(report) + "\n", encoding="utf-8")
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


def _fmt(value) -> str:
    """A value for the Markdown report: floats to 6 significant digits, lists inline."""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    if value is None:
        return "—"
    return str(value)


def _markdown_items(result: dict, depth: int = 0) -> list[str]:
    lines = []
    for key, value in result.items():
        if key == "files":
            continue
        pad = "  " * depth
        if isinstance(value, dict):
            lines.append(f"{pad}- **{key}**:")
            lines += _markdown_items(value, depth + 1)
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            lines.append(f"{pad}- **{key}**: {len(value)} entries (see summary.json)")
        else:
            lines.append(f"{pad}- **{key}**: {_fmt(value)}")
    return lines


def _markdown_section(name: str, result: dict, elapsed: float) -> list[str]:
    lines = [f"## {name}", "", f"(computed in {elapsed:.1f} s; full values in summary.json)", ""]
    lines += _markdown_items(result)
    lines.append("")
    for f in result.get("files", []):
        if str(f).endswith(".png"):
            lines += [f"![{f}]({f})", ""]
        else:
            lines.append(f"- [{f}]({f})")
    lines.append("")
    return lines
