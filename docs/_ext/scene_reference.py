"""``.. scene-reference::``: the reference of the scene files, generated from the code.

For every table of a scene (``[scene]``, ``[model]`` and each report section of
:data:`truss.sections.SECTIONS`) it lists each key with its default (what the section's
``validate({})`` fills in, or :data:`truss.scenes.MODEL_DEFAULTS`) and the rule the
code enforces, taken from the :class:`truss.ParameterError` that
:func:`truss.scenes.load_scene` raises when the key is given a value out of range: the table
cannot drift from the validation.
"""

from __future__ import annotations

import inspect
import json
import pathlib
import re
import tempfile

from sphinx.util.docutils import SphinxDirective

_GOT = re.compile(r"\s*\(got .*\)\s*$")


def _bad_values(default):
    """Values that the check of a key with this default should refuse, most telling first."""
    if isinstance(default, bool):
        return ["maybe"]
    if isinstance(default, int | float):
        return [-1e300, 1e300, "x"]
    if isinstance(default, str):
        return ["no-such-choice", 1]
    if isinstance(default, list):
        return [[-1e300], [1e300], ["x"], "x"]
    return ["x"]


def _toml(value) -> str:
    return json.dumps(value)  # the JSON of numbers, strings, lists and booleans is valid TOML


def _rule(section: str, key: str, default) -> str:
    """The messages of the bad values that the scene loader refuses (the first two kinds)."""
    from truss import ParameterError
    from truss.scenes import load_scene

    found: list[str] = []
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "probe.toml"
        for bad in _bad_values(default):
            path.write_text(f"[{section}]\n{key} = {_toml(bad)}\n", encoding="utf-8")
            try:
                load_scene(path)
            except ParameterError as exc:
                message = _GOT.sub("", str(exc).removeprefix(f"{path.name}: "))
                if message not in found:
                    found.append(message)
            if len(found) == 2 or (found and not isinstance(default, int | float | list)):
                break
    return "; ".join(found) or "any value"


def _sections():
    from truss.scenes import MODEL_DEFAULTS
    from truss.sections import QUANTITIES, SECTIONS

    yield (
        "scene",
        {"name": "(the file name)", "description": "", "accuracy": None, "verify": False},
        "The scene's identity, and its relative accuracy target (none: the scene's settings "
        "are used as given; see the model ladder page).",
    )
    yield (
        "model",
        {**MODEL_DEFAULTS, "alpha": None},
        "The truss shared by every section; ``alpha`` is the clamp angle in radians (none: the "
        "α → 0 limit).",
    )
    yield (
        "accuracy",
        dict.fromkeys(QUANTITIES),
        "Per-quantity relative targets, overriding ``[scene] accuracy``.",
    )
    for name, section in SECTIONS.items():
        defaults = section.validate({}, name)
        doc = (inspect.getmodule(section.study).__doc__ or "").strip().splitlines()[0]
        yield name, {"enabled": True, **defaults}, f"Provided by :mod:`truss.sections`: {doc}"


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace("`", "\\`").replace("|", "\\|").replace("*", "\\*")


class SceneReference(SphinxDirective):
    """Tables of every scene key, its default and its rule."""

    def run(self):
        lines = []
        for section, defaults, doc in _sections():
            lines += [f".. rubric:: [{section}]", "", doc, ""]
            lines += [".. list-table::", "   :header-rows: 1", "   :widths: 18 22 60", ""]
            lines += ["   * - key", "     - default", "     - allowed (the check's own words)"]
            for key, default in defaults.items():
                if key.startswith("_"):  # internal: what the section derived, not a key
                    continue
                rule = _rule(section, key, default)
                if section == "scene" and key == "description":
                    rule = "a string"
                if section == "scene" and key == "name":
                    rule = _rule("scene", "name", "?")
                lines += [
                    f"   * - ``{key}``",
                    "     - (none)"
                    if default is None
                    else (f"     - ``{_toml(default)}``" if default != "" else "     - (empty)"),
                    f"     - {_escape(rule)}",
                ]
            lines.append("")
        return self.parse_text_to_nodes("\n".join(lines))


def setup(app):
    app.add_directive("scene-reference", SceneReference)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
