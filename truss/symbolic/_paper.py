"""The paper's printed formulas, transcribed verbatim (for comparison only, never used to compute).

Source: ``imperfections-snap-through.tex``, Section "Simple model". Where the print is
ambiguous the transcription follows the most literal reading and says so. Symbols are those of
:mod:`truss.symbolic._symbols`; ``t_osc`` is a positive symbol.
"""

from __future__ import annotations

import sympy as sp

from ._geometry import theta_L, theta_R, w_L, w_R
from ._symbols import (
    L0C,
    W_A,
    W_S,
    B,
    alpha,
    beta,
    dalpha,
    dl,
    dpsi_A,
    dpsi_S,
    k,
    l0,
    l0c,
    mu,
    psi_A,
    psi_S,
)

__all__ = [
    "t_osc",
    "energy_W_known_part",
    "slaved_widths",
    "coefficients",
    "reduced_energy",
    "kinetic_energy",
    "dyn1B",
    "dyn2B",
    "total_energy",
]

t_osc = sp.Symbol("t_osc", positive=True)


def energy_W_known_part():
    """eq. (energyW): 192 Ũ minus g_U (the part that depends on W_S, W_A)."""
    return (
        24 * W_S * ((L0C - 4) * psi_A**2 + 4 * L0C * (mu + 2 * mu * L0C + psi_S**2)) / L0C
        + 48 * W_A**2
        + 144 * W_S**2
        - 96 * W_A * psi_A * psi_S
    )


def slaved_widths():
    """The printed W_S, W_A."""
    return {
        "W_S": -((L0C - 4) * psi_A**2 + 4 * L0C * (mu * (1 + 2 * L0C) + psi_S**2)) / (12 * L0C),
        "W_A": psi_A * psi_S,
    }


def coefficients():
    """The printed U0, a0…a4, b1…b4. b1's printed ``L_{0c}`` is read as L0C (see the notes)."""
    return {
        "U0": sp.Rational(1, 6) * (2 * beta + (2 + L0C) ** 2 * mu**2),
        "a0": beta / 3,
        "a1": sp.Rational(2, 3) * beta,
        "a2": sp.Rational(4, 3) * beta,
        "a3": 2 * (2 + L0C) / 3,
        "a4": sp.Rational(2, 3),
        "b1": (2 + L0C * (2 + L0C)) / (3 * L0C**2) * beta,
        "b2": (2 + L0C) ** 2 / (6 * L0C),
        "b3": (2 + L0C) / (6 * L0C),
        "b4": (2 + L0C) ** 2 / (24 * L0C**2),
    }


def reduced_energy():
    """eq. (simpleenergy), with the printed coefficients substituted."""
    c = coefficients()
    return (
        sp.Rational(1, 2) * c["a0"] * dalpha * psi_A
        - c["a1"] * psi_S
        + sp.Rational(1, 2) * (c["a2"] - c["a3"] * mu) * psi_S**2
        + sp.Rational(1, 4) * c["a4"] * psi_S**4
        + sp.Rational(1, 2) * (c["b1"] - c["b2"] * mu + c["b3"] * psi_S**2) * psi_A**2
        + sp.Rational(1, 4) * c["b4"] * psi_A**4
        + c["U0"]
    )


def kinetic_energy():
    """eq. (ke): T̃ = (ψ̇_S² + ψ̇_A²/4)/t_osc, dots = d/dt̃ (here the symbols dpsi_S, dpsi_A)."""
    return (dpsi_S**2 + dpsi_A**2 / 4) / t_osc


def dyn1B():
    """eq. (dyn1B): the printed right-hand side of d²ψ_S/dt̃² / t_osc²."""
    c = coefficients()
    return c["a1"] / 2 - (c["a2"] - c["a3"] * mu) * psi_S / 2 - c["a4"] * psi_S**3 / 2


def dyn2B():
    """eq. (dyn2B): the printed right-hand side of d²ψ_A/dt̃² / t_osc²."""
    c = coefficients()
    f = c["b1"] - c["b2"] * mu + c["b3"] * psi_S**2
    return c["a0"] * dalpha - 2 * f * psi_A


def _arctan2_paper(x, y):
    """The paper's ``arctan(x, y)``: two-argument arctangent with x first (= atan2(y, x))."""
    return sp.atan2(y, x)


def total_energy(arctan=_arctan2_paper):
    """eq. (totalenergy) as printed, with the paper's l = 2 l0 + l0c.

    ``arctan(x, y)`` is the two-argument arctangent in the paper's argument order; pass
    ``lambda x, y: sp.atan2(x, y)`` to test the other reading.
    """
    span = 2 * l0 + l0c
    w_c = span - dl - w_L - w_R
    dh = w_L * sp.tan(theta_L) - w_R * sp.tan(theta_R)
    return (
        k / 2 * (l0c - sp.sqrt(w_c**2 + dh**2)) ** 2
        + k / 2 * ((l0 - w_L * sp.sec(theta_L)) ** 2 + (l0 - w_R * sp.sec(theta_R)) ** 2)
        + B / 2 * (arctan(w_c, dh) + theta_L) ** 2
        + B / 2 * (arctan(w_c, dh) - theta_R) ** 2
        + B
        / 2
        * ((theta_L - alpha * (1 + dalpha / 2)) ** 2 + (theta_R - alpha * (1 - dalpha / 2)) ** 2)
    )
