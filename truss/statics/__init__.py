"""Statics of the truss: equilibria, stability, folds and branch points, small oscillations.

Closed forms (in the coefficients a_i, b_i of the reduced energy) where they exist, and
pseudo-arclength continuation of the generated models otherwise (loaded through
:mod:`truss.codegen`). The accelerations of a generated model (:func:`accel`,
:func:`accel_jacobian`) are exported for the dynamics built on them. μ and
ψ are dimensionless; frequencies are per natural time ``t̂ = α √(k/m) t``; periods are given in
natural time units and in units of ``t_osc`` (the paper's time ``t̃ = t̂ / t_osc``).
"""

from ._api import (
    CriticalPoints,
    ExactCriticalPoints,
    branch,
    critical_points,
    equilibrium,
    exact_critical_points,
    from_reduced,
    imperfect_fold,
    natural_period,
    oscillation_periods,
    to_reduced,
    truss_for_thresholds,
)
from ._closed_form import (
    NoAsymmetricInstability,
    fold_closed_form,
    loss_of_inverted_state,
    pitchfork_closed_form,
    symmetric_equilibria,
)
from ._continuation import Branch, SpecialPoint, continue_branch
from ._equilibrium import Equilibrium, Mode, accel, accel_jacobian, newton_equilibrium

__all__ = [
    "Branch",
    "CriticalPoints",
    "ExactCriticalPoints",
    "Equilibrium",
    "Mode",
    "NoAsymmetricInstability",
    "SpecialPoint",
    "accel",
    "accel_jacobian",
    "branch",
    "truss_for_thresholds",
    "continue_branch",
    "critical_points",
    "equilibrium",
    "exact_critical_points",
    "fold_closed_form",
    "from_reduced",
    "imperfect_fold",
    "loss_of_inverted_state",
    "newton_equilibrium",
    "natural_period",
    "oscillation_periods",
    "pitchfork_closed_form",
    "symmetric_equilibria",
    "to_reduced",
]
