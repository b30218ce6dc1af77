"""Named constants of the paper, used wherever a default needs one.

Each value is the paper's printed number; where the toolkit derives a more precise value it says
so (the derived value is what the computations use whenever they compute it).

``T_OSC``
    The truss time unit ``t_osc`` of the paper's eq. (toscDefn), printed ``9.477``, in natural time
    units ``t̂ = α √(k/m) t``: the rates ``|μ̇|`` of the truss are per ``t_osc``. (The period it
    names, the symmetric mode of the natural state at ``μ = 1/4``, is computed by
    :func:`truss.statics.critical_points` as 9.4790 for β = 0.110, L0C = 0.655.)
``T_STAR``
    The rod's time unit ``t* = 0.108 L² √(ρbh/B)`` of the paper (Sec. II A), in units of
    ``L² √(ρA/B)``: the rates of the rod are per ``t*``. (The period it names, the lowest mode of
    the natural shallow arch at ``μ = 1/4``, is 0.10865: :func:`truss.rod.shallow_natural_period`.)
``BETA``, ``L0C``
    The truss parameters chosen by the paper (after Wang et al. 2024) so that ``μ_c = 1/4`` and
    ``μ* ≈ 0.247``.
``MU_C``, ``MU_STAR``
    The paper's printed bifurcation points of the arch: the asymmetric instability ``μ_c = 1/4``
    and the fold ``μ* ≈ 0.247`` (the shallow-arch closed form gives 0.247050:
    :func:`truss.rod.shallow_fold`).
"""

from __future__ import annotations

__all__ = ["T_OSC", "T_STAR", "BETA", "L0C", "MU_C", "MU_STAR"]

#: The paper's t_osc (natural time units); the truss rates are per t_osc.
T_OSC: float = 9.477
#: The paper's t* in units of L²√(ρA/B); the rod rates are per t*.
T_STAR: float = 0.108
#: β of the paper's truss.
BETA: float = 0.110
#: L0C of the paper's truss.
L0C: float = 0.655
#: The paper's μ_c (asymmetric instability of the symmetric arch).
MU_C: float = 0.25
#: The paper's printed μ* (fold of the inverted state).
MU_STAR: float = 0.247
