"""Equations of motion of each model level, as first-order systems in natural time.

Every model is a Lagrangian system ``L = T − U`` (energies in units of k l0² α⁴, time
t^ = α sqrt(k/m) t) with a constant mass matrix, so the Euler–Lagrange equations are
``M q'' = −∂U/∂q``:

``"quartic"``
    q = (ψ_S, ψ_A), T = ψ_S'² + ψ_A'²/4 (M = diag(2, 1/2)), U = the full reduced energy.
``"linear"``
    The paper's dyn1B/dyn2B: the quartic equations to first order in ψ_A (the ψ_S equation at
    ψ_A = 0, the ψ_A equation linear in ψ_A). Its ``potential`` is the reduced energy truncated
    at O(ψ_A²); the linear equations are not exactly its Euler–Lagrange equations (the ψ_S
    equation drops ``−b3 ψ_S ψ_A²/2``), so it is not exactly conserved.
``"exact"``
    q = (x_L, y_L, x_R, y_R) (units of l0), T = |q'|²/(2α²) (M = I/α²), U = the exact energy.
"""

from __future__ import annotations

import sympy as sp

from . import _geometry as G
from ._symbols import (
    L0C,
    alpha,
    beta,
    dalpha,
    dmu,
    dpsi_A,
    dpsi_S,
    mu,
    psi_A,
    psi_S,
)

__all__ = [
    "LEVELS",
    "reduced_model",
    "exact_model",
    "exact_conversions",
]

LEVELS = ("linear", "quartic", "exact")


def _first_order(q, v, mass_diag, potential):
    acc = [sp.expand(-sp.diff(potential, qi) / mi) for qi, mi in zip(q, mass_diag, strict=True)]
    return [*v, *acc]


def reduced_model(level: str, reduced_energy) -> dict:
    """States, parameters, right-hand side and energies of a reduced model level.

    Parameters
    ----------
    level : {"linear", "quartic"}
    reduced_energy
        Ũ(ψ_S, ψ_A; μ, δα̂, β, L0C) in the code's sign convention.
    """
    q = (psi_S, psi_A)
    v = (dpsi_S, dpsi_A)
    mass = (sp.Integer(2), sp.Rational(1, 2))
    kinetic = dpsi_S**2 + dpsi_A**2 / 4
    if level == "quartic":
        potential = reduced_energy
        rhs = _first_order(q, v, mass, potential)
    elif level == "linear":
        eps = sp.Symbol("eps_A")
        scaled = sp.expand(reduced_energy.subs(psi_A, eps * psi_A))
        potential = sum((scaled.coeff(eps, j) for j in range(3)), sp.S.Zero)  # O(psi_A^2)
        acc_s = sp.expand(-sp.diff(reduced_energy, psi_S).subs(psi_A, 0) / mass[0])
        force_a = sp.expand(-sp.diff(reduced_energy, psi_A).subs(psi_A, eps * psi_A))
        force_a = force_a.coeff(eps, 0) + force_a.coeff(eps, 1)
        acc_a = sp.expand(force_a / mass[1])
        rhs = [*v, acc_s, acc_a]
    else:
        raise ValueError(f"level must be 'linear' or 'quartic' (got {level!r})")
    return {
        "states": (psi_S, psi_A, dpsi_S, dpsi_A),
        "params": (mu, dalpha, beta, L0C),
        "rhs": tuple(rhs),
        "potential": sp.expand(potential),
        "kinetic": kinetic,
        "mass": mass,
    }


def exact_model() -> dict:
    """States, parameters, right-hand side and energies of the exact finite-α truss."""
    q = G.MASS_STATES
    v = G.MASS_VELOCITIES
    potential = G.exact_energy_masses()
    kinetic = G.exact_kinetic_masses()
    mass = (1 / alpha**2,) * 4
    acc = [-sp.diff(potential, qi) * alpha**2 for qi in q]
    return {
        "states": (*q, *v),
        "params": (mu, dalpha, alpha, beta, L0C),
        "rhs": (*v, *acc),
        "potential": potential,
        "kinetic": kinetic,
        "mass": mass,
    }


def exact_conversions(widths: dict) -> dict:
    """Maps between the exact state and the reduced variables (code sign convention).

    ``to_reduced``: exact state -> (ψ_S, ψ_A, ψ_S', ψ_A', W_S, W_A, W_S', W_A') with
    θ = atan2(y, x), ψ_S = (θ_L+θ_R)/(2α), ψ_A = (θ_L−θ_R)/α, x = 1 − α²Ω/2,
    Ω_L = μ − W_S + W_A, Ω_R = μ − W_S − W_A (exact inverses of the rescalings).
    ``from_widths``: the inverse map. ``from_slaved``: (ψ_S, ψ_A, ψ_S', ψ_A') -> exact state with
    W_S, W_A at their slaved (leading-order) values and W' by the chain rule (with μ' = dmu).
    All velocities are d/dt^ (natural time).
    """
    x_l, y_l, x_r, y_r, vx_l, vy_l, vx_r, vy_r = G.MASS_STATES + G.MASS_VELOCITIES
    th_l = sp.atan2(y_l, x_l)
    th_r = sp.atan2(y_r, x_r)
    dth_l = (x_l * vy_l - y_l * vx_l) / (x_l**2 + y_l**2)
    dth_r = (x_r * vy_r - y_r * vx_r) / (x_r**2 + y_r**2)
    om_l = 2 * (1 - x_l) / alpha**2
    om_r = 2 * (1 - x_r) / alpha**2
    dom_l = -2 * vx_l / alpha**2
    dom_r = -2 * vx_r / alpha**2
    to_reduced = (
        (th_l + th_r) / (2 * alpha),
        (th_l - th_r) / alpha,
        (dth_l + dth_r) / (2 * alpha),
        (dth_l - dth_r) / alpha,
        mu - (om_l + om_r) / 2,
        (om_l - om_r) / 2,
        dmu - (dom_l + dom_r) / 2,
        (dom_l - dom_r) / 2,
    )
    ps, pa, vps, vpa, ws, wa, vws, vwa = sp.symbols(
        "psi_S psi_A dpsi_S dpsi_A W_S W_A dW_S dW_A", real=True
    )

    def inverse(ps, pa, vps, vpa, ws, wa, vws, vwa):
        out = []
        vel = []
        for sgn in (1, -1):
            th = alpha * (ps + sgn * pa / 2)
            dth = alpha * (vps + sgn * vpa / 2)
            om = mu - ws + sgn * wa
            dom = dmu - vws + sgn * vwa
            x = 1 - alpha**2 * om / 2
            dx = -(alpha**2) * dom / 2
            y = x * sp.tan(th)
            dy = dx * sp.tan(th) + x * (1 + sp.tan(th) ** 2) * dth
            out += [x, y]
            vel += [dx, dy]
        return (*out, *vel)

    from_widths = inverse(ps, pa, vps, vpa, ws, wa, vws, vwa)
    w_s, w_a = widths["W_S"], widths["W_A"]
    rates = {psi_S: dpsi_S, psi_A: dpsi_A, mu: dmu}

    def d_dt(expr):
        return sum((sp.diff(expr, s) * r for s, r in rates.items()), sp.S.Zero)

    from_slaved = inverse(psi_S, psi_A, dpsi_S, dpsi_A, w_s, w_a, d_dt(w_s), d_dt(w_a))
    return {
        "to_reduced": to_reduced,
        "from_widths": from_widths,
        "from_widths_args": (ps, pa, vps, vpa, ws, wa, vws, vwa),
        "from_slaved": from_slaved,
    }
