"""Small-clamp-angle expansion of the truss energy and the reduced (two-mode) model.

Scalings (the paper's eq. "rescalings", with the sign convention of ψ_A chosen below):
lengths in units of l0, energies in units of k l0² α⁴, ``l0c = L0C l0``, ``B = β α² k l0²/3``,
``dl = α² μ l`` with ``l = 2 l0 + l0c = (2 + L0C) l0``, angles ``theta = α psi`` and

* ``convention="code"`` (used everywhere in the toolkit): ψ_A = (θ_L − θ_R)/α, i.e.
  ``theta_L = α(ψ_S + ψ_A/2)``, ``theta_R = α(ψ_S − ψ_A/2)``, and
  ``w_L = l0[1 − α²(μ − W_S + W_A)/2]``, ``w_R = l0[1 − α²(μ − W_S − W_A)/2]``.
  This is the paper's first definition (θ_L = θ_S + θ_A/2) and the convention in which the
  paper's dynamical equation dyn2B (``+ a0 δα̂`` on the right-hand side) holds.
* ``convention="paper"``: the paper's eq. "rescalings" literally, ``theta_L = α(ψ_S − ψ_A/2)``
  and ``w_L = l0[1 − α²(μ − W_S − W_A)/2]``: the convention in which the paper's printed energy
  (``+ a0 δα̂ ψ_A/2``) holds. The two differ by (ψ_A, W_A) → (−ψ_A, −W_A).

The expansion is done by truncated-series composition in α (module ``_series``): the energy is
O(α⁴) exactly (the coefficients of α⁰…α³ vanish identically, which is checked).
"""

from __future__ import annotations

import sympy as sp

from . import _series as S
from ._symbols import (
    COEFFICIENT_SYMBOLS,
    L0C,
    W_A,
    W_S,
    beta,
    dalpha,
    dmu,
    dpsi_A,
    dpsi_S,
    dW_A,
    dW_S,
    mu,
    psi_A,
    psi_S,
)

__all__ = [
    "CONVENTIONS",
    "rescaled_variables",
    "expanded_energy",
    "slaved_widths",
    "reduced_energy",
    "coefficient_table",
    "expanded_kinetic_energy",
    "inertial_kinetic_correction",
    "paper_form",
]

CONVENTIONS = ("code", "paper")
_eps = sp.Symbol("epsilon", positive=True)  # the bookkeeping parameter: alpha


def _sign(convention: str) -> int:
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {CONVENTIONS} (got {convention!r})")
    return 1 if convention == "code" else -1


def rescaled_variables(convention: str = "code") -> dict:
    """ψ_L, ψ_R (side angles/α) and Ω_L, Ω_R (w = l0[1 − α² Ω/2]) in terms of ψ_S, ψ_A, W."""
    s = _sign(convention)
    return {
        "psi_L": psi_S + s * psi_A / 2,
        "psi_R": psi_S - s * psi_A / 2,
        "Omega_L": mu - W_S + s * W_A,
        "Omega_R": mu - W_S - s * W_A,
    }


def _energy_series(convention: str, order: int = 4, mu_length: str = "l"):
    v = rescaled_variables(convention)
    n = order
    eps = _eps
    if mu_length not in ("l", "l0"):
        raise ValueError(f"mu_length must be 'l' or 'l0' (got {mu_length!r})")
    ref = (2 + L0C) if mu_length == "l" else 1  # dl = alpha^2 mu * ref (units of l0)
    th_l = S.from_poly(eps * v["psi_L"], eps, n)
    th_r = S.from_poly(eps * v["psi_R"], eps, n)
    w_l = S.from_poly(1 - eps**2 * v["Omega_L"] / 2, eps, n)
    w_r = S.from_poly(1 - eps**2 * v["Omega_R"] / 2, eps, n)
    span = S.from_poly((2 + L0C) - eps**2 * mu * ref, eps, n)
    w_c = S.sub(S.sub(span, w_l), w_r)
    dh = S.sub(S.mul(w_l, S.tan(th_l)), S.mul(w_r, S.tan(th_r)))
    l_c = S.sqrt(S.add(S.mul(w_c, w_c), S.mul(dh, dh)))
    dth = S.atan(S.mul(dh, S.inv(w_c)))  # atan2(dh, w_c) with w_c > 0
    l_l = S.mul(w_l, S.sec(th_l))
    l_r = S.mul(w_r, S.sec(th_r))
    one = S.const(1, n)

    def sq(a):
        return S.mul(a, a)

    springs = S.scale(
        S.add(S.add(sq(S.sub(l_l, one)), sq(S.sub(l_r, one))), sq(S.sub(l_c, S.const(L0C, n)))),
        sp.Rational(1, 2),
    )
    clamp_l = S.sub(th_l, S.from_poly(eps * (1 + dalpha / 2), eps, n))
    clamp_r = S.sub(th_r, S.from_poly(eps * (1 - dalpha / 2), eps, n))
    joint_l = S.add(th_l, dth)
    joint_r = S.sub(dth, th_r)
    angles = S.add(S.add(sq(clamp_l), sq(clamp_r)), S.add(sq(joint_l), sq(joint_r)))
    # B/2 = beta alpha^2/6 (units k l0^2): multiply by eps^2 = shift by two orders.
    torsion = S.scale((sp.S.Zero, sp.S.Zero) + tuple(angles[: n - 1]), beta / 6)
    return S.add(springs, torsion)


def expanded_energy(convention: str = "code", mu_length: str = "l"):
    """Ũ(ψ_S, ψ_A, W_S, W_A; μ, δα̂, β, L0C): the O(α⁴) energy, in units of k l0² α⁴.

    ``mu_length`` is the reference length of μ: ``"l"`` (μ = δl/(α² l), l = 2 l0 + l0c, the
    paper's definition and the toolkit's) or ``"l0"`` (μ = δl/(α² l0), only to show that it
    does not reproduce the printed coefficients). Raises if a lower-order coefficient
    (α⁰…α³) does not vanish identically.
    """
    ser = _energy_series(convention, 4, mu_length)
    for j in range(4):
        if sp.cancel(ser[j]) != 0:  # pragma: no cover - a derivation error
            raise ArithmeticError(f"energy has a nonzero O(alpha^{j}) term: {ser[j]}")
    return sp.expand(ser[4])


def _collect_rational(expr, syms):
    """Collect a polynomial in ``syms`` with each coefficient ``factor``-ed (rational in L0C)."""
    poly = sp.Poly(sp.expand(expr), *syms)
    out = sp.S.Zero
    for powers, c in poly.terms():
        mono = sp.Mul(*[s**p for s, p in zip(syms, powers, strict=True)])
        out += sp.factor(sp.cancel(c)) * mono
    return out


def slaved_widths(energy=None, convention: str = "code") -> dict:
    """W_S, W_A minimising the O(α⁴) energy (it is quadratic in W, positive definite)."""
    if energy is None:
        energy = expanded_energy(convention)
    grad = [sp.diff(energy, w) for w in (W_S, W_A)]
    hess = sp.Matrix(2, 2, lambda i, j: sp.diff(grad[i], (W_S, W_A)[j]))
    if any(sp.diff(h, s) != 0 for h in hess for s in (W_S, W_A, psi_S, psi_A, mu)):
        raise ArithmeticError("energy is not quadratic in W_S, W_A")  # pragma: no cover
    rhs = sp.Matrix([-g.subs({W_S: 0, W_A: 0}) for g in grad])
    sol = hess.LUsolve(rhs)
    return {
        "W_S": _collect_rational(sol[0], (psi_S, psi_A, mu)),
        "W_A": _collect_rational(sol[1], (psi_S, psi_A, mu)),
    }


def reduced_energy(energy=None, widths=None, convention: str = "code"):
    """Ũ(ψ_S, ψ_A; μ, δα̂, β, L0C): the O(α⁴) energy at the slaved widths."""
    if energy is None:
        energy = expanded_energy(convention)
    if widths is None:
        widths = slaved_widths(energy, convention)
    red = energy.subs({W_S: widths["W_S"], W_A: widths["W_A"]})
    return _collect_rational(red, (psi_S, psi_A, mu, dalpha))


def coefficient_table(reduced, convention: str = "code") -> dict:
    """a0..a4, b1..b4 and U0 read off the reduced energy in the paper's form.

    ``Ũ = ∓½ a0 δα̂ ψ_A − a1 ψ_S + ½(a2 − a3 μ)ψ_S² + ¼ a4 ψ_S⁴ + ½(b1 − b2 μ + b3 ψ_S²)ψ_A²
    + ¼ b4 ψ_A⁴ + U0`` (upper sign: ``convention="code"``). Raises if the reduced energy has any
    term outside this form.
    """
    s = _sign(convention)
    poly = sp.Poly(sp.expand(reduced), psi_S, psi_A)

    def c(i, j):
        return sp.expand(poly.coeff_monomial(psi_S**i * psi_A**j))

    c_a = c(0, 1)
    a0 = sp.cancel(-2 * s * c_a / dalpha)
    c_s2 = c(2, 0)
    c_a2 = c(0, 2)
    table = {
        "a0": a0,
        "a1": -c(1, 0),
        "a2": 2 * c_s2.subs(mu, 0),
        "a3": -2 * sp.diff(c_s2, mu),
        "a4": 4 * c(4, 0),
        "b1": 2 * c_a2.subs(mu, 0),
        "b2": -2 * sp.diff(c_a2, mu),
        "b3": 2 * c(2, 2),
        "b4": 4 * c(0, 4),
        "U0": c(0, 0),
    }
    table = {key: sp.factor(sp.cancel(val)) for key, val in table.items()}
    # Everything must be accounted for: rebuild the paper's form and compare.
    t = table
    rebuilt = paper_form(table, convention)
    rest = sp.expand(sp.cancel(sp.expand(reduced - rebuilt)))
    if rest != 0:  # pragma: no cover - a derivation error
        raise ArithmeticError(f"reduced energy has terms outside the paper's form: {rest}")
    for key in ("a0", "a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4"):
        if any(sp.diff(t[key], x) != 0 for x in (mu, dalpha, psi_S, psi_A)):
            raise ArithmeticError(f"{key} depends on a state or mu: {t[key]}")  # pragma: no cover
    return table


def paper_form(table: dict | None = None, convention: str = "code"):
    """The reduced energy in the paper's form, in terms of the coefficient symbols a0…b4, U0.

    With ``table`` (from :func:`coefficient_table`) the symbols are replaced by their values.
    """
    s = _sign(convention)
    t = {c.name: c for c in COEFFICIENT_SYMBOLS} if table is None else table
    return (
        -s * t["a0"] * dalpha * psi_A / 2
        - t["a1"] * psi_S
        + (t["a2"] - t["a3"] * mu) * psi_S**2 / 2
        + t["a4"] * psi_S**4 / 4
        + (t["b1"] - t["b2"] * mu + t["b3"] * psi_S**2) * psi_A**2 / 2
        + t["b4"] * psi_A**4 / 4
        + t["U0"]
    )


def expanded_kinetic_energy(convention: str = "code", order: int = 6) -> tuple:
    """Series coefficients of T/(k l0² α⁴) from the paper's polar form, in powers of α.

    Velocities are derivatives with respect to the natural time t^ = α sqrt(k/m) t (symbols
    ``dpsi_S, dpsi_A, dW_S, dW_A, dmu``). Returns the tuple of coefficients of α⁰, α¹, …,
    α^(order-4): element 0 is the leading kinetic energy (``dpsi_S² + dpsi_A²/4``).
    """
    v = rescaled_variables(convention)
    eps = _eps
    n = order
    rates = {psi_S: dpsi_S, psi_A: dpsi_A, W_S: dW_S, W_A: dW_A, mu: dmu}

    def d_dt(expr):  # time derivative (natural time) of an expression in the slow variables
        return sum((sp.diff(expr, q) * qd for q, qd in rates.items()), sp.S.Zero)

    total = S.const(0, n)
    for side in ("L", "R"):
        th = S.from_poly(eps * v[f"psi_{side}"], eps, n)
        w = S.from_poly(1 - eps**2 * v[f"Omega_{side}"] / 2, eps, n)
        length = S.mul(w, S.sec(th))  # l = w sec(theta)
        th_dot = S.from_poly(eps * d_dt(v[f"psi_{side}"]), eps, n)
        l_dot = tuple(sp.expand(d_dt(c)) for c in length)
        # T/(k l0^2) = alpha^2/2 [l^2 theta'^2 + l'^2]  (natural time, m omega^2 = k)
        term = S.add(S.mul(S.mul(length, length), S.mul(th_dot, th_dot)), S.mul(l_dot, l_dot))
        total = S.add(total, term)
    total = S.scale(total, sp.Rational(1, 2))
    # multiply by alpha^2 and divide by alpha^4: coefficient j of the result is total[j + 2]
    for j in range(2):
        if sp.expand(total[j]) != 0:  # pragma: no cover
            raise ArithmeticError("kinetic energy has a term below O(alpha^4)")
    return tuple(sp.expand(total[j]) for j in range(2, n + 1))


def inertial_kinetic_correction(convention: str = "code"):
    """Inertial-frame minus polar-form kinetic energy, T/(k l0² α⁴), to leading order.

    With the left clamp fixed and the right clamp moving (right clamp at ``l - dl``), the right
    mass's inertial horizontal velocity is ``-(dl' + w_R')`` while the polar form, written about
    the moving clamp, sees only ``-w_R'``. The difference ``m(dl' w_R' + dl'²/2)`` is returned
    as its leading term in α (it is O(α²) relative to the leading kinetic energy); for a
    constant clamp velocity it is a total time derivative plus a constant and does not change
    the equations of motion.
    """
    v = rescaled_variables(convention)
    eps = _eps
    rates = {psi_S: dpsi_S, psi_A: dpsi_A, W_S: dW_S, W_A: dW_A, mu: dmu}
    w_r = 1 - eps**2 * v["Omega_R"] / 2
    wr_dot = sum((sp.diff(w_r, q) * qd for q, qd in rates.items()), sp.S.Zero)
    dl_dot = eps**2 * (2 + L0C) * dmu
    # T/(k l0^2 alpha^4) = alpha^2/2 * (...)/alpha^4
    corr = sp.expand(eps**2 * (dl_dot * wr_dot + dl_dot**2 / 2) / eps**4)
    return sp.expand(corr)


EPSILON = _eps
