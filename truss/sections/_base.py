"""What a report section is: one small protocol, and the context every section computes in."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

from ..engine import Targets

__all__ = ["Context", "Section"]


@dataclass(frozen=True)
class Context:
    """What every section of one scene is computed with.

    Attributes
    ----------
    model : dict
        The scene's validated ``[model]`` table: ``beta`` (β), ``l0c`` (L0C), ``t_osc`` (the
        time unit of the paper's rates, in natural time units α√(k/m)·t) and ``alpha`` (the
        clamp angle in radians, None for the α → 0 limit).
    accuracy : truss.engine.Targets
        The scene's accuracy targets (``[scene] accuracy``, ``[accuracy]``, ``verify``, α).
    progress : callable or None
        ``progress(done, total)``, told of the section's progress in steps of its own (see
        :meth:`step`); None: no one is told.
    """

    model: dict
    accuracy: Targets = field(default_factory=Targets)
    progress: Callable[[int, int], None] | None = field(default=None, compare=False)

    def step(self, done: int, total: int) -> None:
        """Report that ``done`` of the section's ``total`` steps are finished."""
        if self.progress is not None:
            self.progress(done, total)

    def with_progress(self, progress) -> Context:
        """The same context, reporting its steps to ``progress(done, total)``."""
        return replace(self, progress=progress)

    @classmethod
    def of(cls, model: dict, accuracy: Targets | None = None) -> Context:
        """The context of ``model``; without targets, those of its α alone."""
        return cls(dict(model), accuracy or Targets(alpha=model.get("alpha")))

    @property
    def truss(self) -> dict:
        """``beta``, ``l0c`` and ``t_osc`` as floats (the keyword arguments of the science)."""
        return {k: float(self.model[k]) for k in ("beta", "l0c", "t_osc")}


@dataclass(frozen=True)
class Section:
    """One section of the main job's report.

    Attributes
    ----------
    name : str
        Its scene table (``[name]``) and its part of the report.
    validate : callable
        ``validate(table, prefix) -> config``: check every key of the table as written (naming
        ``prefix.key`` and the allowed range in a :class:`~truss.ParameterError`) and fill the
        defaults. Called once per scene, when the scene is loaded.
    study : callable
        ``study(config, context) -> data``: compute the section (asking the engine for each of
        its quantities) and return its study data, which :mod:`truss.report` renders.
    """

    name: str
    validate: Callable[[dict, str], dict]
    study: Callable[[dict, Context], object]
