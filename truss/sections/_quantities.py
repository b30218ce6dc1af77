"""The quantities the report sections ask the engine for, with the parts of their error models
that are their own.

The engine (:mod:`truss.engine`) knows the ladder and the measured laws; each
:class:`~truss.engine.Quantity` here says which rungs can compute it, which reduction laws
apply to it and what else its model error depends on once it is computed.
"""

from __future__ import annotations

import numpy as np

from asymptotics import FLOAT64_FLOOR

from ..engine import Quantity
from ._rod_agreement import rod_agreement

__all__ = [
    "AMPLIFICATION",
    "CRITICAL_EQUATION",
    "CRITICAL_POINTS",
    "CRITICAL_RATE",
    "QUANTITIES",
    "ROD_CHECK",
]

#: The truss rungs that integrate an experiment.
_TRUSS_RUNGS = ("linear", "quartic", "exact")


def _amplification_error(rung, request, outcome, models) -> np.ndarray:
    """The amplification's model error that depends on the run: beyond the measured rates no
    truss rung is validated at finite α; the linear model's error grows with its own
    max|ψ_A| (relative, per point)."""
    ind = outcome.indicators
    extra = np.zeros(np.shape(outcome.values))
    if request.alpha is not None and rung in _TRUSS_RUNGS:
        extra = np.where(ind["rate"] > models.reduction_rate_max, np.inf, extra)
    if rung == "linear":
        extra = extra + models.linear_error(ind["max_abs_psi_a"], ind["rate"])
    return extra


def _amplification_limits(models) -> str:
    return (
        f"linear model: max|psi_A| <= {models.linear_m_max:g}, rate <= "
        f"{models.linear_rate_max:g} per t_osc"
    )


def _amplification_notes(rung: str) -> tuple[str, ...]:
    """On the exact truss, how it reproduces the rod over the calibrated validity map."""
    if rung != "exact":
        return ()
    agree = rod_agreement("exact", "growth")
    if not agree["scenarios"]:
        return ()
    return (
        "the error against the rod is not in the estimate: over the calibrated validity map "
        f"the exact truss reproduces the rod's growth to 10 % in {agree['within_10']:.0%} of "
        f"{agree['scenarios']} scenarios (median difference {agree['median_rel_diff']:.0%})",
    )


CRITICAL_POINTS = Quantity(
    "critical_points",
    "mu_c, mu_star (dimensionless end-shortenings) and t_osc (natural time units) of the "
    "perfect truss",
    ("closed-form", "exact"),
    False,
    reduction_keys=("mu_c", "mu_star", "t_osc"),
    solvers={"exact": "continuation"},
)

CRITICAL_RATE = Quantity(
    "critical_rate",
    "the adiabatic critical unloading rate |mu'|_c per t_osc, with kappa and c (on the "
    "perfect, symmetric trajectory psi_A = 0, where the linear and quartic models agree; "
    "the exact truss has no critical-rate solver)",
    ("linear",),
    True,
    reduction_keys=("critical_rate",),
)

AMPLIFICATION = Quantity(
    "amplification",
    "max|psi_A| over the window (and amplification, growth) against the unloading rate",
    _TRUSS_RUNGS,
    True,
    reduction_keys=("amplification",),
    a_posteriori=_amplification_error,
    limits=_amplification_limits,
    notes=_amplification_notes,
)

CRITICAL_EQUATION = Quantity(
    "critical_equation",
    "the temporal maxima of the critical parabolic-cylinder equation (closed form)",
    ("closed-form",),
    False,
    # the float64 fundamental system, else the closed form at the digits the target needs
    precisions=(("float64", FLOAT64_FLOOR), ("closed-form", 0.0)),
)

ROD_CHECK = Quantity(
    "rod_check",
    "the discrete-elastic-rod arch: thresholds, snap mu, amplification and growth",
    ("rod",),
    True,
)

#: Every quantity a scene can ask for, by name (the keys of a scene's ``[accuracy]`` table).
QUANTITIES: dict[str, Quantity] = {
    q.name: q for q in (CRITICAL_POINTS, CRITICAL_RATE, AMPLIFICATION, CRITICAL_EQUATION, ROD_CHECK)
}
