"""Values printed in the paper, kept for comparison only (never used as inputs by default)."""

from __future__ import annotations

from dataclasses import dataclass

from truss.constants import T_OSC

__all__ = ["PaperValues", "PAPER_VALUES"]


@dataclass(frozen=True)
class PaperValues:
    """Numbers quoted in the paper's Section "Simple model" and Appendix A.

    Attributes
    ----------
    c : float
        Forcing of the critical equation, c = a0 t_osc / sqrt(kappa) ("≈ 0.385").
    kappa : float
        f''(t*) at the critical trajectory, per t_osc² (the paper's time t̃ = t̂/t_osc).
    t_osc : float
        Period of small oscillations at mu = 1/4, in natural time units α·sqrt(k/m)·t.
    rate_c : float
        Critical unloading rate |μ̇|_c, per t_osc (paper's t̃).
    argmax_phi_da, argmax_phi_osc : float
        Times τ (dimensionless, the critical equation's time) of the temporal maxima of
        φ_δα̂ and φ_osc quoted in the text.
    """

    c: float = 0.385
    kappa: float = 0.819
    t_osc: float = T_OSC
    rate_c: float = 0.96
    argmax_phi_da: float = 1.41
    argmax_phi_osc: float = 1.17


#: The paper's values (comparison only).
PAPER_VALUES = PaperValues()
