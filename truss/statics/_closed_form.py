"""Closed forms of the perfect (δα̂ = 0) reduced model in terms of the coefficients a_i, b_i.

The reduced energy is (see :mod:`truss.symbolic`; the sign of the ``a0`` term is irrelevant here)::

    U = ± ½ a0 δα̂ ψ_A - a1 ψ_S + ½ (a2 - a3 μ) ψ_S² + ¼ a4 ψ_S⁴
        + ½ f(ψ_S; μ) ψ_A² + ¼ b4 ψ_A⁴ + U0,      f = b1 - b2 μ + b3 ψ_S².

With δα̂ = 0 the symmetric equilibria (ψ_A = 0) solve the cubic
``g(ψ) = a4 ψ³ + (a2 - a3 μ) ψ - a1 = 0``: for ``μ > μ*`` it has three real roots, the
*inverted* state (most negative root, stable while ``f > 0``), the saddle (middle root) and the
*natural* state (positive root).

Fold ``μ*`` (saddle-node of the symmetric branches): ``g = g' = 0`` gives
``ψ* = -(a1 / (2 a4))^{1/3}`` and ``μ* = (a2 + 3 (a1² a4 / 4)^{1/3}) / a3``.

Asymmetric instability ``μ_c`` (pitchfork, branch point): ``g = 0`` and ``f = 0`` on the
inverted branch. Eliminating ``μ = (b1 + b3 ψ²)/b2`` from ``g`` gives the cubic
``(a4 - a3 b3/b2) ψ³ + (a2 - a3 b1/b2) ψ - a1 = 0``; for the truss ``a3 b3 = a4 b2`` identically
(both sides are ``(2 + L0C)²/(9 L0C)`` with the paper's coefficients), so it is linear and
``ψ_c = a1 / (a2 - a3 b1/b2)``, ``μ_c = (b1 + b3 ψ_c²) / b2``. The code solves the general
cubic and uses the linear form only when its leading coefficient vanishes to rounding.

Small oscillations: with the kinetic energy ``T = ½ m_S ψ̇_S² + ½ m_A ψ̇_A²`` (natural time;
the masses ``m_S``, ``m_A`` are read from the generated ``kinetic``), about a symmetric state
``ω_S² = (a2 - a3 μ + 3 a4 ψ_S²) / m_S`` and ``ω_A² = f / m_A`` (per natural time squared).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "NoAsymmetricInstability",
    "loss_of_inverted_state",
    "symmetric_equilibria",
    "fold_closed_form",
    "pitchfork_closed_form",
    "modal_masses",
    "omega_symmetric",
    "omega_antisymmetric",
]


class NoAsymmetricInstability(ValueError):
    """The asymmetric instability does not occur on the inverted branch (the fold is first)."""


def _cubic_real_roots(c3: float, c2: float, c1: float, c0: float) -> np.ndarray:
    """Real roots of ``c3 x³ + c2 x² + c1 x + c0``, sorted, Newton-polished."""
    roots = np.roots([c3, c2, c1, c0])
    real = []
    scale = max(1.0, *np.abs(roots))
    for r in roots:
        if abs(r.imag) <= 1e-7 * scale:
            x = float(r.real)
            for _ in range(3):
                p = ((c3 * x + c2) * x + c1) * x + c0
                dp = (3 * c3 * x + 2 * c2) * x + c1
                if dp == 0:
                    break
                x -= p / dp
            real.append(x)
    return np.sort(np.array(real))


def symmetric_equilibria(mu: float, coef: dict) -> dict:
    """Symmetric equilibria ψ_S of the perfect reduced model at ``μ``.

    Returns
    -------
    dict
        ``{"inverted": ψ or None, "saddle": ψ or None, "natural": ψ}`` (ψ_S, dimensionless).
    """
    r = _cubic_real_roots(coef["a4"], 0.0, coef["a2"] - coef["a3"] * mu, -coef["a1"])
    if len(r) >= 3:
        return {"inverted": float(r[0]), "saddle": float(r[1]), "natural": float(r[-1])}
    return {"inverted": None, "saddle": None, "natural": float(r[-1])}


def fold_closed_form(coef: dict) -> tuple[float, float]:
    """The fold of the symmetric branches: ``(μ*, ψ*)``."""
    a1, a2, a3, a4 = coef["a1"], coef["a2"], coef["a3"], coef["a4"]
    mu_star = (a2 + 3.0 * np.cbrt(a1 * a1 * a4 / 4.0)) / a3
    psi_star = -np.cbrt(a1 / (2.0 * a4))
    return float(mu_star), float(psi_star)


def pitchfork_closed_form(coef: dict) -> tuple[float, float]:
    """The asymmetric instability of the inverted state: ``(μ_c, ψ_c)``.

    Raises
    ------
    NoAsymmetricInstability
        If no root of the elimination cubic lies on the inverted branch (then ``ψ_c >= ψ*``:
        the inverted state is lost at the fold, as for β large or L0C small).
    """
    a1, a2, a3, a4 = coef["a1"], coef["a2"], coef["a3"], coef["a4"]
    b1, b2, b3 = coef["b1"], coef["b2"], coef["b3"]
    c3 = a4 - a3 * b3 / b2
    c1 = a2 - a3 * b1 / b2
    if abs(c3) <= 1e-13 * max(abs(a4), abs(a3 * b3 / b2)):
        candidates = [a1 / c1] if c1 != 0 else []
    else:
        candidates = list(_cubic_real_roots(c3, 0.0, c1, -a1))
    _, psi_star = fold_closed_form(coef)
    for psi in sorted(candidates):
        mu = (b1 + b3 * psi * psi) / b2
        # on the inverted branch: the symmetric stiffness g'(ψ) > 0 and ψ < ψ* < 0
        if psi < psi_star and a4 * 3 * psi * psi + a2 - a3 * mu > 0:
            return float(mu), float(psi)
    raise NoAsymmetricInstability(
        "for these coefficients the symmetric fold comes first: f > 0 on the whole inverted "
        "branch, which is lost at the fold mu* (psi_c >= psi*), not by the asymmetric mode"
    )


def loss_of_inverted_state(coef: dict) -> tuple[float, str]:
    """``(μ, kind)`` at which the perfect inverted state is lost when μ decreases: the
    asymmetric pitchfork ``("pitchfork", μ_c)`` if it lies on the inverted branch, otherwise
    the symmetric fold ``("fold", μ*)``."""
    try:
        return pitchfork_closed_form(coef)[0], "pitchfork"
    except NoAsymmetricInstability:
        return fold_closed_form(coef)[0], "fold"


def modal_masses(kinetic, params: tuple) -> tuple[float, float]:
    """``(m_S, m_A)`` with ``T = ½ m_S ψ̇_S² + ½ m_A ψ̇_A²``, read from a generated ``kinetic``.

    ``T`` is quadratic in the velocities, so ``m = 2 T(unit velocity)`` exactly.
    """
    m_s = 2.0 * float(kinetic(np.array([0.0, 0.0, 1.0, 0.0]), *params))
    m_a = 2.0 * float(kinetic(np.array([0.0, 0.0, 0.0, 1.0]), *params))
    return m_s, m_a


def omega_symmetric(psi_s: float, mu: float, coef: dict, m_s: float) -> float:
    """Symmetric angular frequency about a symmetric state (per natural time); NaN-free.

    Raises ``ValueError`` if the state is not stable in the symmetric direction.
    """
    k = coef["a2"] - coef["a3"] * mu + 3.0 * coef["a4"] * psi_s * psi_s
    if not k > 0:
        raise ValueError(f"symmetric stiffness {k:g} <= 0 at psi_s={psi_s:g}, mu={mu:g}")
    return math.sqrt(k / m_s)


def omega_antisymmetric(psi_s: float, mu: float, coef: dict, m_a: float) -> float:
    """Antisymmetric angular frequency ``sqrt(f/m_A)`` about a symmetric state (per natural
    time). Raises ``ValueError`` if ``f <= 0``."""
    f = coef["b1"] - coef["b2"] * mu + coef["b3"] * psi_s * psi_s
    if not f > 0:
        raise ValueError(f"antisymmetric stiffness f={f:g} <= 0 at psi_s={psi_s:g}, mu={mu:g}")
    return math.sqrt(f / m_a)
