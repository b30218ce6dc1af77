"""The statics section of the main job: the critical points of the truss at the scene's α.

Scene table ``[statics]`` (every key optional):

==============  ==========================================  =========
key             meaning                                     default
==============  ==========================================  =========
``model_level``  "closed-form" (α → 0) or "exact" (finite α)  chosen
==============  ==========================================  =========

Without ``model_level`` the engine (:mod:`truss.engine`) chooses: the closed forms when their
measured reduction error ``C α²`` meets the scene's accuracy target at ``[model] alpha``, the
exact truss otherwise. Nothing is integrated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine import Outcome, answer
from ..statics import critical_points, exact_critical_points
from ..validation import ParameterError, as_choice
from ._base import Context, Section
from ._quantities import CRITICAL_POINTS

__all__ = ["SECTION", "StaticsStudy", "critical_points_outcome"]

_LEVELS = ("closed-form", "exact")
_KEYS = ("mu_c", "mu_star", "t_osc")


def _validate(table: dict, prefix: str = "statics") -> dict:
    """Check the ``[statics]`` table (``model_level`` only)."""
    if not isinstance(table, dict):
        raise ParameterError(f"{prefix} must be a table")
    for key in table:
        if key != "model_level":
            raise ParameterError(f"{prefix}.{key} is not a known key (allowed: model_level)")
    out = {"model_level": None}
    if "model_level" in table:
        out["model_level"] = as_choice(f"{prefix}.model_level", table["model_level"], _LEVELS)
    return out


def critical_points_outcome(attempt, subset, *, beta: float, l0c: float):
    """The engine's ``compute`` for ``critical_points``: (μ_c, μ*, t_osc) on one rung.

    Its payload is ``(values, found)``: the dict of ``mu_c``, ``mu_star``, ``t_osc`` and the
    object they were read from (:class:`truss.statics.CriticalPoints` on the closed forms,
    :class:`truss.statics.ExactCriticalPoints` on the exact truss).
    """
    if attempt.model == "closed-form":
        found = critical_points(beta=beta, l0c=l0c)
        values = np.array([found.mu_c, found.mu_star, found.t_osc])
        err = 1e-14 * np.abs(values)  # closed forms in float64
    else:
        found = exact_critical_points(attempt.alpha, beta=beta, l0c=l0c)
        values = np.array([found.mu_c, found.mu_star, found.t_osc])
        err = found.tolerance * np.abs(values)
    payload = (dict(zip(_KEYS, values, strict=True)), found)
    if subset is not None:
        values, err = values[subset], err[subset]
    return Outcome(values=values, integration_error=err, payload=payload)


@dataclass(frozen=True)
class StaticsStudy:
    """The statics section's results.

    Attributes
    ----------
    values : dict
        ``mu_c``, ``mu_star`` (dimensionless) and ``t_osc`` (natural time units).
    alpha : float or None
        The clamp angle (radians) they hold at; None: the α → 0 limit.
    choices : tuple of truss.engine.Choice
    """

    values: dict
    alpha: float | None
    choices: tuple


def _study(config: dict, context: Context) -> StaticsStudy:
    """Compute the critical points with the rung the engine picks."""
    accuracy = context.accuracy
    req = accuracy.request(CRITICAL_POINTS, model=config["model_level"])
    beta, l0c = context.truss["beta"], context.truss["l0c"]
    outcome, choice = answer(
        req, lambda att, sub: critical_points_outcome(att, sub, beta=beta, l0c=l0c)
    )
    return StaticsStudy(values=outcome.payload[0], alpha=accuracy.alpha, choices=(choice,))


#: The ``[statics]`` section.
SECTION = Section("statics", _validate, _study)
