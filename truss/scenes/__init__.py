"""Declarative scenes: one TOML file configures one scenario of the main job.

A scene has a ``[scene]`` table (``name``, ``description``, and optionally ``accuracy``, a
relative accuracy target for every quantity, and ``verify = true|false``), a ``[model]`` table
with the truss parameters shared by every part (``beta``, ``l0c``, ``t_osc`` and optionally
the clamp angle ``alpha`` in radians), an optional ``[accuracy]`` table of per-quantity targets
(keys of :data:`truss.sections.QUANTITIES`), and one table per part of the report
(``[statics]``, ``[dynamics]``, ``[asymptotics]``, ``[rod]``), each with an optional
``enabled = true|false``. Every key is checked: an unknown key, a wrong type or a value out of
range is a :class:`~truss.ParameterError` naming ``section.key`` and the allowed range.

With an accuracy target, the engine (:mod:`truss.engine`) picks for each quantity the lowest
model rung and the cheapest method and tolerance whose measured error model meets it, at the
scene's α; ``summary.json`` lists every choice.

The shipped default scene is ``default`` (``truss/scenes/default.toml``).
"""

from __future__ import annotations

import pathlib
import re
import tomllib
from dataclasses import dataclass, field

from ..engine import Targets, targets_from_scene
from ..sections import QUANTITIES, SECTIONS, Context
from ..validation import (
    T_OSC_RANGE,
    ParameterError,
    as_beta,
    as_in_range,
    as_l0c,
    as_positive_in_range,
    check_scene_types,
)

__all__ = ["MODEL_DEFAULTS", "Scene", "load_scene", "shipped_scenes"]

_HERE = pathlib.Path(__file__).resolve().parent

#: Truss parameters shared by every section (dimensionless; see :mod:`truss.symbolic`).
MODEL_DEFAULTS = {"beta": 0.110, "l0c": 0.655, "t_osc": 9.477}

_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


@dataclass(frozen=True)
class Scene:
    """A validated scene.

    Attributes
    ----------
    name : str
        Short name, used for the default output folder ``results/<name>``.
    description : str
        Free text.
    source : pathlib.Path or None
        The file the scene was read from.
    model : dict
        ``beta`` (bending-to-stretching ratio β, dimensionless), ``l0c`` (L0C, dimensionless),
        ``t_osc`` (the time unit of the paper's rates, in natural time units α√(k/m)·t).
    sections : dict
        The validated configurations of the enabled report sections (each table checked once,
        its defaults filled), in report order (:data:`truss.sections.SECTIONS`).
    accuracy : truss.engine.Targets
        ``[scene] accuracy`` (relative target), ``[scene] verify``, the per-quantity
        ``[accuracy]`` table and ``[model] alpha``: what the engine (:mod:`truss.engine`)
        chooses each quantity's model rung, method and tolerance for.
    """

    name: str
    description: str
    source: pathlib.Path | None
    model: dict
    sections: dict = field(default_factory=dict)
    accuracy: Targets = field(default_factory=Targets)

    @property
    def context(self) -> Context:
        """What every section of the scene is computed with (truss and accuracy targets)."""
        return Context(self.model, self.accuracy)


def shipped_scenes() -> dict[str, pathlib.Path]:
    """Return the scenes shipped with the package, by name."""
    return {p.stem: p for p in sorted(_HERE.glob("*.toml"))}


def _check_keys(table: dict, allowed, prefix: str) -> None:
    for key in table:
        if key not in allowed:
            raise ParameterError(
                f"{prefix}.{key} is not a known key (allowed: {', '.join(sorted(allowed))})"
            )


def _validate_model(table) -> dict:
    if not isinstance(table, dict):
        raise ParameterError("model must be a table")
    table = dict(table)
    _check_keys(table, {*MODEL_DEFAULTS, "alpha"}, "model")
    alpha = table.pop("alpha", None)
    if alpha is not None:
        alpha = as_in_range("model.alpha (radians)", alpha, 0.0, 1.0, lo_open=True, hi_open=True)
    check_scene_types(table, MODEL_DEFAULTS, "model")
    model = dict(MODEL_DEFAULTS)
    checks = {
        "beta": as_beta,
        "l0c": as_l0c,
        "t_osc": lambda n, x: as_positive_in_range(n, x, *T_OSC_RANGE),
    }
    for key, value in table.items():
        model[key] = checks[key](f"model.{key}", value)
    model["alpha"] = alpha
    return model


def load_scene(source: str | pathlib.Path = "default") -> Scene:
    """Read and validate a scene.

    Parameters
    ----------
    source : str or path-like
        The name of a shipped scene (see :func:`shipped_scenes`) or the path of a TOML file.

    Returns
    -------
    Scene

    Raises
    ------
    ParameterError
        If the file is missing or is not valid TOML, or any key or value is invalid; the message
        names the file and ``section.key``.
    """
    shipped = shipped_scenes()
    path = shipped.get(str(source)) if str(source) in shipped else pathlib.Path(source)
    if not path.is_file():
        raise ParameterError(
            f"scene must be the path of a TOML file or one of {', '.join(map(repr, shipped))} "
            f"(got {str(source)!r})"
        )
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError(f"scene file {path} is not valid TOML: {exc}") from None
    try:
        return _validate(data, path)
    except ParameterError as exc:
        raise ParameterError(f"{path.name}: {exc}") from None


def _validate(data: dict, path: pathlib.Path | None) -> Scene:
    _check_keys(data, {"scene", "model", "accuracy", *SECTIONS}, "scene file")
    head = data.get("scene", {})
    if not isinstance(head, dict):
        raise ParameterError("scene must be a table")
    _check_keys(head, {"name", "description", "accuracy", "verify"}, "scene")
    name = head.get("name", path.stem if path else "scene")
    if not isinstance(name, str) or not _NAME_RE.match(name):
        raise ParameterError(
            f"scene.name must be 1-64 characters of letters, digits, '_', '-', '.' (got {name!r})"
        )
    description = head.get("description", "")
    if not isinstance(description, str):
        raise ParameterError(f"scene.description must be a string (got {description!r})")
    model = _validate_model(data.get("model", {}))
    accuracy = targets_from_scene(head, data.get("accuracy"), model["alpha"], QUANTITIES)
    sections = {}
    for key, section in SECTIONS.items():
        table = data.get(key, {})
        if not isinstance(table, dict):
            raise ParameterError(f"{key} must be a table")
        table = dict(table)
        enabled = table.pop("enabled", True)
        if not isinstance(enabled, bool):
            raise ParameterError(f"{key}.enabled must be true or false (got {enabled!r})")
        # a disabled section is checked too (unknown keys, types, ranges), but not run
        config = section.validate(table, key)
        if enabled:
            sections[key] = config
    return Scene(
        name=name,
        description=description,
        source=path,
        model=model,
        sections=sections,
        accuracy=accuracy,
    )
