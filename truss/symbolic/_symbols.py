"""The SymPy symbols shared by every derivation step.

Physical quantities (dimensional): ``k`` (linear-spring stiffness), ``m`` (each mass), ``l0``
(natural length of the side springs), ``l0c`` (natural length of the central spring), ``B``
(torsion-spring stiffness), ``alpha`` (mean clamp angle, radians), ``dalpha`` (relative clamp
imperfection δα̂ = δα/α, dimensionless: the clamps are at α(1 ± δα̂/2), + on the left) and
``dl`` (imposed end-shortening δl).

Reduced (dimensionless) quantities of the small-α expansion: ``psi_S``, ``psi_A`` (angles / α),
``W_S``, ``W_A`` (width changes / (α² l0)), ``mu`` (end-shortening / (α² l), l = 2 l0 + l0c),
``beta`` (B = β α² k l0² / 3) and ``L0C`` (= l0c / l0).
"""

from __future__ import annotations

import sympy as sp

__all__ = [
    "k",
    "m",
    "l0",
    "l0c",
    "B",
    "alpha",
    "dalpha",
    "dl",
    "psi_S",
    "psi_A",
    "W_S",
    "W_A",
    "mu",
    "beta",
    "L0C",
    "dpsi_S",
    "dpsi_A",
    "dW_S",
    "dW_A",
    "dmu",
    "x_L",
    "y_L",
    "x_R",
    "y_R",
    "dx_L",
    "dy_L",
    "dx_R",
    "dy_R",
    "LATEX_NAMES",
    "COEFFICIENT_SYMBOLS",
]

k, m, l0, l0c, B, alpha = sp.symbols("k m l0 l0c B alpha", positive=True)
dalpha, dl = sp.symbols("dalpha dl", real=True)

psi_S, psi_A, W_S, W_A, mu = sp.symbols("psi_S psi_A W_S W_A mu", real=True)
beta, L0C = sp.symbols("beta L0C", positive=True)

# Velocities: derivatives with respect to the natural time t^ = alpha*sqrt(k/m)*t.
dpsi_S, dpsi_A, dW_S, dW_A, dmu = sp.symbols("dpsi_S dpsi_A dW_S dW_A dmu", real=True)

# Exact truss in the masses' coordinates (units of l0), each mass relative to its own clamp:
# x_L (x_R) is the horizontal distance of the left (right) mass from the left (right) clamp,
# measured towards the centre; y_L, y_R are the heights above the clamps.
x_L, y_L, x_R, y_R = sp.symbols("x_L y_L x_R y_R", real=True)
dx_L, dy_L, dx_R, dy_R = sp.symbols("dx_L dy_L dx_R dy_R", real=True)

# The coefficients of the reduced energy, as symbols (their values: truss.symbolic.coefficients()).
COEFFICIENT_SYMBOLS = tuple(
    sp.Symbol(name, real=True)
    for name in ("a0", "a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4", "U0")
)

LATEX_NAMES = {
    psi_S: r"\psi_S",
    psi_A: r"\psi_A",
    W_S: "W_S",
    W_A: "W_A",
    mu: r"\mu",
    beta: r"\beta",
    L0C: "L_{0C}",
    dalpha: r"\delta\hat{\alpha}",
    dpsi_S: r"\psi_S'",
    dpsi_A: r"\psi_A'",
    alpha: r"\alpha",
}
