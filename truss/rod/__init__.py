"""Planar discrete-elastic-rod solver for the snapping arch, and the truss-versus-rod check.

The compiled core (:mod:`truss._rodcore`, C++17) models the clamped strip as a planar discrete
elastic rod (Bergou et al. 2008/2010): stretching, bending with the discrete curvature
2 tan(φ/2), lumped masses, analytic gradient and banded Hessian, Newton with a banded LU, and
Newmark-β (β = 1/4, γ = 1/2) or implicit-Euler time stepping with step rejection.

Units: the core uses L = B = ρA = 1; this API gives times in units of t* (0.108 L²√(ρA/B) by
default), rates |μ̇| per t*, angles in rad, body forces in B/L³. Sign convention: the clamps
point up (tangent +α(1 + δα̂/2) at the left end, −α(1 − δα̂/2) at the right end), the natural
state has midpoint height h > 0, the inverted state h < 0; θ is the midpoint tangent angle,
counter-clockwise from +x. See :mod:`truss.rod._model`.
"""

from ._check import check, mapping_factor
from ._core import RodSolverError
from ._model import LOADINGS, SCHEMES, T_STAR, WINDOWS, ArchSpec, Protocol, RodResult
from ._run import critical_mu, equilibrium, fold_mu, inverted_branch, modes, run
from ._section import RodStudy, study, validate_scene_section
from ._shallow import (
    clamped_beam_frequencies,
    clamped_buckling_loads,
    shallow_bifurcation,
    shallow_fold,
    shallow_mu,
    shallow_natural_height,
    shallow_natural_period,
    shallow_natural_tau,
)

__all__ = [
    "LOADINGS",
    "SCHEMES",
    "T_STAR",
    "WINDOWS",
    "ArchSpec",
    "Protocol",
    "RodResult",
    "RodSolverError",
    "RodStudy",
    "check",
    "clamped_beam_frequencies",
    "clamped_buckling_loads",
    "critical_mu",
    "equilibrium",
    "fold_mu",
    "inverted_branch",
    "mapping_factor",
    "modes",
    "run",
    "shallow_bifurcation",
    "shallow_fold",
    "shallow_mu",
    "shallow_natural_height",
    "shallow_natural_period",
    "shallow_natural_tau",
    "study",
    "validate_scene_section",
]
