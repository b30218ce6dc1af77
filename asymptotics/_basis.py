"""Exact solutions of the homogeneous equation φ'' + τ²φ = 0 and of ψ'' + τ²ψ = 1.

All functions take and return mpmath numbers and work at the *current* mpmath precision (the
caller sets it, see :mod:`asymptotics._precision`). τ is the dimensionless time of the critical
equation (see :mod:`asymptotics._scaling`).

Bases of the homogeneous equation
---------------------------------
Parabolic-cylinder basis (the paper's Appendix A)::

    u1(τ) = D_{-1/2}((1+i)τ),   u2(τ) = D_{-1/2}((-1+i)τ),   W{u1, u2} = u1 u2' - u1' u2 = √2.

The Wronskian follows from the values at τ = 0: D_{-1/2}(0) = √π / (2^{1/4} Γ(3/4)),
D'_{-1/2}(0) = -2^{1/4} √π / Γ(1/4), so W = -2 D(0) D'(0) = 2π / (Γ(1/4) Γ(3/4)) = √2.
Derivatives use D'_ν(z) = (z/2) D_ν(z) - D_{ν+1}(z) (DLMF 12.8.2 with a = -ν - 1/2).

Real basis (W{e, o} = 1, e even, o odd, e(0) = o'(0) = 1, e'(0) = o(0) = 0)::

    e(τ) = ₀F₁(; 3/4; -τ⁴/16) = Γ(3/4) 2^{-1/2} |τ|^{1/2} J_{-1/4}(τ²/2),
    o(τ) = τ ₀F₁(; 5/4; -τ⁴/16) = Γ(5/4) 2^{1/2} sgn(τ) |τ|^{1/2} J_{1/4}(τ²/2).

Connection: u1 = D0 e + (1+i) D0' o and u2 = D0 e + (-1+i) D0' o with D0 = D_{-1/2}(0),
D0' = D'_{-1/2}(0).

Particular solutions of ψ'' + τ²ψ = 1
--------------------------------------
``P(τ) = (τ²/2) ₁F₂(1; 5/4, 3/2; -τ⁴/16)`` has P(0) = P'(0) = 0: it is variation of parameters
on either basis from τ = 0 (a Lommel function: P = 2^{-5/4} √τ s_{-1/4,1/4}(τ²/2) for τ > 0). Its
derivative is ``P'(τ) = τ ₁F₂(1; 1/2, 5/4; -τ⁴/16)``.

The *slow* solution S(τ) — the unique solution with the algebraic asymptotic expansion
S ~ τ⁻² - 6τ⁻⁶ + 252τ⁻¹⁰ - ... as τ → -∞, i.e. with no free oscillation in the past — is
``S = P + s0 e + s1 o`` with ``s0 = √π Γ(5/4)/Γ(3/4)`` and ``s1 = √(π/2)``: these are
S(0) = ∫_0^∞ o(s) ds and S'(0) = ∫_0^∞ e(s) ds from variation of parameters from -∞ (Weber's
integrals ∫_0^∞ x^μ J_ν(x) dx). Equivalently S is √τ times the Lommel function S_{-1/4,1/4}(τ²/2)
reflected to τ < 0.
"""

from __future__ import annotations

import mpmath as mp

__all__ = [
    "d_basis",
    "real_basis",
    "particular",
    "slow",
    "wronskian_d",
    "d_at_zero",
    "slow_at_zero",
    "bessel_basis",
]


def wronskian_d():
    """W{u1, u2} in closed form, 2π/(Γ(1/4)Γ(3/4)) = √2, at the current precision."""
    return 2 * mp.pi / (mp.gamma(mp.mpf(1) / 4) * mp.gamma(mp.mpf(3) / 4))


def d_at_zero():
    """(D_{-1/2}(0), D'_{-1/2}(0)) in closed form."""
    d0 = mp.sqrt(mp.pi) / (mp.mpf(2) ** (mp.mpf(1) / 4) * mp.gamma(mp.mpf(3) / 4))
    d0p = -(mp.mpf(2) ** (mp.mpf(1) / 4)) * mp.sqrt(mp.pi) / mp.gamma(mp.mpf(1) / 4)
    return d0, d0p


def d_basis(tau, derivatives: bool = True):
    """Return (u1, u2, u1', u2') at τ: u1 = D_{-1/2}((1+i)τ), u2 = D_{-1/2}((-1+i)τ).

    Four evaluations of mpmath's ``pcfd`` (D_{-1/2} and D_{1/2} at both arguments); two with
    ``derivatives=False`` (then u1', u2' are None).
    """
    tau = mp.mpf(tau)
    half = mp.mpf(1) / 2
    out = []
    for k in (mp.mpc(1, 1), mp.mpc(-1, 1)):
        z = k * tau
        dm = mp.pcfd(-half, z)
        if not derivatives:
            out.append((dm, None))
            continue
        dp = mp.pcfd(half, z)
        out.append((dm, k * (z / 2 * dm - dp)))
    (u1, du1), (u2, du2) = out
    return u1, u2, du1, du2


def real_basis(tau, derivatives: bool = True):
    """Return (e, o, e', o') at τ, through ₀F₁ (exact; see module docstring).

    With ``derivatives=False`` e', o' are None (two ₀F₁ evaluations instead of four).
    """
    tau = mp.mpf(tau)
    z = -(tau**4) / 16
    e = mp.hyp0f1(mp.mpf(3) / 4, z)
    o = tau * mp.hyp0f1(mp.mpf(5) / 4, z)
    if not derivatives:
        return e, o, None, None
    de = -(tau**3) / 3 * mp.hyp0f1(mp.mpf(7) / 4, z)
    do = mp.hyp0f1(mp.mpf(1) / 4, z)
    return e, o, de, do


def bessel_basis(tau):
    """(e, o) at τ through Bessel functions J_{∓1/4}(τ²/2) (an independent route for tests)."""
    tau = mp.mpf(tau)
    x = tau**2 / 2
    r = mp.sqrt(abs(tau))
    e = mp.gamma(mp.mpf(3) / 4) / mp.sqrt(2) * r * mp.besselj(-mp.mpf(1) / 4, x)
    o = mp.gamma(mp.mpf(5) / 4) * mp.sqrt(2) * mp.sign(tau) * r * mp.besselj(mp.mpf(1) / 4, x)
    if tau == 0:
        e = mp.mpf(1)
    return e, o


def particular(tau, derivatives: bool = True):
    """(P, P') at τ: the solution of ψ'' + τ²ψ = 1 with P(0) = P'(0) = 0 (P' None if not
    ``derivatives``)."""
    tau = mp.mpf(tau)
    z = -(tau**4) / 16
    p = tau**2 / 2 * mp.hyp1f2(1, mp.mpf(5) / 4, mp.mpf(3) / 2, z)
    if not derivatives:
        return p, None
    dp = tau * mp.hyp1f2(1, mp.mpf(1) / 2, mp.mpf(5) / 4, z)
    return p, dp


def slow_at_zero():
    """(S(0), S'(0)) = (√π Γ(5/4)/Γ(3/4), √(π/2)) for the slow solution of ψ'' + τ²ψ = 1."""
    return mp.sqrt(mp.pi) * mp.gamma(mp.mpf(5) / 4) / mp.gamma(mp.mpf(3) / 4), mp.sqrt(mp.pi / 2)


def slow(tau, basis: str = "real", derivatives: bool = True):
    """(S, S') at τ: the solution of ψ'' + τ²ψ = 1 with no free oscillation as τ → -∞.

    ``basis="real"`` adds the homogeneous part in (e, o); ``basis="d"`` in (u1, u2) (the real
    part is returned; the imaginary part is rounding noise). S' is None if not ``derivatives``.
    """
    p, dp = particular(tau, derivatives)
    s0, s1 = slow_at_zero()
    if basis == "real":
        e, o, de, do = real_basis(tau, derivatives)
        if not derivatives:
            return p + s0 * e + s1 * o, None
        return p + s0 * e + s1 * o, dp + s0 * de + s1 * do
    # (s0, s1) at τ = 0 in the D basis: A u1(0) + B u2(0) = s0, A u1'(0) + B u2'(0) = s1.
    d0, d0p = d_at_zero()
    w = wronskian_d()
    a = (s0 * mp.mpc(-1, 1) * d0p - s1 * d0) / w
    b = (s1 * d0 - s0 * mp.mpc(1, 1) * d0p) / w
    u1, u2, du1, du2 = d_basis(tau, derivatives)
    if not derivatives:
        return p + mp.re(a * u1 + b * u2), None
    return p + mp.re(a * u1 + b * u2), dp + mp.re(a * du1 + b * du2)
