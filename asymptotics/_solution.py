"""Closed-form solution of the critical equation ψ̃'' = c − τ²ψ̃ from τ0 = −τ_i.

ψ̃ = φ_δα̂ + γ φ_osc (eqn decomp of the paper), with

* φ_osc'' = −τ²φ_osc, φ_osc(−τ_i) = 1, φ_osc'(−τ_i) = 0;
* φ_δα̂'' = c − τ²φ_δα̂, with the initial data of the chosen *convention* at τ = −τ_i:

  ``"consistent"`` (default)
      the quasi-static equilibrium c/τ² and its τ-derivative at τ = −τ_i:
      φ(−τ_i) = c/τ_i², φ'(−τ_i) = +2c/τ_i³.
  ``"printed"``
      the slope printed in the paper, φ'(−τ_i) = −2c/τ_i³ (the derivative of c/τ² at +τ_i).
  ``"slow"``
      the exact slow solution, no free oscillation at all (the τ_i → ∞ limit of both).

Every solution is written as w·S(τ) + A u1(τ) + B u2(τ) (D basis, the paper's Appendix A) or
w·S(τ) + a e(τ) + b o(τ) (real basis), S the slow solution for c = 1 (see :mod:`._basis`).
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np

from truss.validation import TAU_I_MAX, ParameterError, as_choice, as_finite, as_positive

from . import _basis
from ._ode import solve_mpmath
from ._precision import check_digits, working_dps
from ._scaling import CriticalEquation

__all__ = [
    "CONVENTIONS",
    "BASES",
    "CriticalSolution",
    "initial_data",
    "osc_coefficients",
    "paper_osc_coefficients",
]

CONVENTIONS = ("consistent", "printed", "slow")
BASES = ("d", "real")
_WHICH = ("phi_da", "phi_osc", "psi")


# TAU_I_MAX (truss.validation, 30) is the largest start time of the API, the CLI and scenes: the
# cost of the closed form grows with τ_i (4.4 s for one temporal maximum at τ_i = 30, against
# 0.5 s at τ_i = 8; τ_i = 200 takes minutes).
#: The largest τ_i a solution accepts: :data:`TAU_I_MAX` plus the phase period of the
#: phase-optimal scan, ``sqrt(TAU_I_MAX² + 4π)``.
TAU_I_LIMIT: float = math.sqrt(TAU_I_MAX**2 + 4 * math.pi)


def _as_c(c) -> float:
    if isinstance(c, CriticalEquation):
        return c.c
    return as_positive("c", c)


def initial_data(c, tau_i, convention: str = "consistent"):
    """Initial data (τ0, φ_δα̂(τ0), φ_δα̂'(τ0)) of the imperfection part, at τ0 = −τ_i.

    Values are mpmath numbers at the current precision (``"slow"`` evaluates the slow solution).
    """
    c = mp.mpf(_as_c(c))
    t = mp.mpf(tau_i)
    convention = as_choice("convention", convention, CONVENTIONS)
    if convention == "consistent":
        return -t, c / t**2, 2 * c / t**3
    if convention == "printed":
        return -t, c / t**2, -2 * c / t**3
    s, ds = _basis.slow(-t)
    return -t, c * s, c * ds


def osc_coefficients(tau_i):
    """(A, B) of φ_osc = A u1 + B u2 in the simplest form: A = u2'(−τ_i)/√2, B = −u1'(−τ_i)/√2.

    Explicitly, with D_ν ≡ D_ν evaluated at (1−i)τ_i for A and at (−1−i)τ_i for B,
    A = [iτ_i D_{−1/2} + (1−i) D_{1/2}]/√2 and B = [iτ_i D_{−1/2} + (1+i) D_{1/2}]/√2.
    """
    t = mp.mpf(tau_i)
    half = mp.mpf(1) / 2
    za, zb = mp.mpc(1, -1) * t, mp.mpc(-1, -1) * t
    a = (mp.j * t * mp.pcfd(-half, za) + mp.mpc(1, -1) * mp.pcfd(half, za)) / mp.sqrt(2)
    b = (mp.j * t * mp.pcfd(-half, zb) + mp.mpc(1, 1) * mp.pcfd(half, zb)) / mp.sqrt(2)
    return a, b


def paper_osc_coefficients(tau_i):
    """(A, B, denominator) exactly as printed in the paper's Appendix A."""
    t = mp.mpf(tau_i)
    half = mp.mpf(1) / 2
    a_, b_ = mp.mpc(1, -1) * t, mp.mpc(-1, -1) * t
    dm_a, dp_a = mp.pcfd(-half, a_), mp.pcfd(half, a_)
    dm_b, dp_b = mp.pcfd(-half, b_), mp.pcfd(half, b_)
    den = 2 * dm_a * dp_b + dm_b * (mp.mpc(2, 2) * t * dm_a - 2 * mp.j * dp_a)
    num_a = mp.mpc(1, 1) * t * dm_a - 2 * mp.j * dp_a
    num_b = mp.mpc(1, 1) * t * dm_b + 2 * dp_b
    return num_a / den, num_b / den, den


class CriticalSolution:
    """ψ̃ = φ_δα̂ + γ φ_osc of the critical equation, in closed form at arbitrary precision.

    Parameters
    ----------
    c : float or CriticalEquation
        Forcing of the critical equation (no default: take it from the truss with
        :meth:`CriticalEquation.from_truss`, or :meth:`CriticalEquation.paper` for comparison).
    tau_i : float
        Start time: the solution starts at τ = −τ_i (τ_i > 0, dimensionless).
    convention : {"consistent", "printed", "slow"}
        Initial data of φ_δα̂ (see module docstring).
    digits : int
        Target decimal digits (≥ 15). The working precision adds guard digits and the
        cancellation estimate τ²/ln 10 (see :mod:`asymptotics._precision`).
    basis : {"d", "real"}
        Homogeneous basis used: D_{−1/2}((±1+i)τ) (default, Appendix A) or the real ₀F₁ basis.
    initial : (float, float), optional
        Explicit data (φ_δα̂(−τ_i), φ_δα̂'(−τ_i)) (floats or mpmath numbers, kept exactly);
        overrides ``convention`` (then "custom").
    """

    def __init__(self, c, tau_i, *, convention="consistent", digits=30, basis="d", initial=None):
        self.c = _as_c(c)
        self.tau_i = as_positive("tau_i", tau_i)
        if self.tau_i > TAU_I_LIMIT:
            raise ParameterError(
                f"tau_i must be a finite number in (0, {TAU_I_MAX:g}] (the phase-optimal scan "
                f"reaches sqrt(tau_i^2 + 4 pi) = {TAU_I_LIMIT:.6g}) (got {tau_i!r})"
            )
        if initial is not None:
            vals = []
            for k, v in enumerate(initial):
                if isinstance(v, mp.mpf) and mp.isfinite(v):
                    vals.append(v)  # keep arbitrary-precision data exact
                else:
                    vals.append(as_finite(f"initial[{k}]", v))
            if len(vals) != 2:
                raise ParameterError(f"initial must be a pair (value, slope) (got {initial!r})")
            self._initial = tuple(vals)
            convention = "custom"
        else:
            self._initial = None
            convention = as_choice("convention", convention, CONVENTIONS)
        self.convention = convention
        self.digits = check_digits(digits)
        self.basis = as_choice("basis", basis, BASES)
        self.coef_dps = working_dps(self.digits, self.tau_i)
        with mp.workdps(self.coef_dps):
            self._coefficients()

    # -- construction -----------------------------------------------------------------------
    def _fit(self, t0, dpsi, ddpsi):
        """Homogeneous coefficients matching residual data (dpsi, ddpsi) at τ0."""
        if self.basis == "d":
            u1, u2, du1, du2 = _basis.d_basis(t0)
            w = _basis.wronskian_d()
            return (dpsi * du2 - ddpsi * u2) / w, (ddpsi * u1 - dpsi * du1) / w
        e, o, de, do = _basis.real_basis(t0)  # W{e, o} = 1
        return dpsi * do - ddpsi * o, ddpsi * e - dpsi * de

    def _coefficients(self):
        if self._initial is None:
            t0, y0, dy0 = initial_data(self.c, self.tau_i, self.convention)
        else:
            t0 = -mp.mpf(self.tau_i)
            y0, dy0 = mp.mpf(self._initial[0]), mp.mpf(self._initial[1])
        self.tau0 = t0
        self.y0, self.dy0 = y0, dy0
        c = mp.mpf(self.c)
        if self.convention == "slow":
            self._da = (c, mp.mpf(0), mp.mpf(0))
        else:
            s, ds = _basis.slow(t0)
            self._da = (c, *self._fit(t0, y0 - c * s, dy0 - c * ds))
        self._osc = (mp.mpf(0), *self._fit(t0, mp.mpf(1), mp.mpf(0)))

    @property
    def coefficients(self) -> dict:
        """Coefficients (w, p, q): φ = w·S + p·b1 + q·b2 for the basis (b1, b2) in use."""
        return {"phi_da": self._da, "phi_osc": self._osc, "basis": self.basis}

    # -- evaluation ------------------------------------------------------------------------
    def eval_dps(self, tau) -> int:
        """Working precision (decimal digits) used to evaluate at τ."""
        return working_dps(self.digits, abs(float(tau)))

    def _combine(self, coef, tau, derivative):
        w, p, q = coef
        out = mp.mpf(0)
        if w != 0:
            s = _basis.slow(tau, derivatives=derivative)
            out += w * s[1 if derivative else 0]
        if p == 0 and q == 0:
            return out
        if self.basis == "d":
            u1, u2, du1, du2 = _basis.d_basis(tau, derivative)
            h = p * du1 + q * du2 if derivative else p * u1 + q * u2
            scale = abs(p) + abs(q)
            if abs(mp.im(h)) > scale * mp.mpf(10) ** (-self.digits):
                raise ArithmeticError(
                    f"imaginary part {mp.nstr(mp.im(h), 3)} of a real solution at "
                    f"tau={mp.nstr(tau, 8)}: precision insufficient"
                )
            return out + mp.re(h)
        e, o, de, do = _basis.real_basis(tau, derivative)
        return out + (p * de + q * do if derivative else p * e + q * o)

    def value(self, which: str, tau, *, gamma=0, derivative: bool = False):
        """φ_δα̂, φ_osc or ψ̃ (``which``) or its τ-derivative at τ, as an mpmath number.

        The precision is that of :meth:`eval_dps` (the result carries ~``digits`` digits); the
        ambient ``mpmath.mp`` precision plays no part.
        """
        return self._value(which, tau, gamma, derivative, None)

    def _value(self, which, tau, gamma, derivative, dps):
        """:meth:`value` at ``dps`` working digits (``None``: :meth:`eval_dps` of τ)."""
        which = as_choice("which", which, _WHICH)
        g = as_finite("gamma", gamma)
        if dps is None:
            dps = self.eval_dps(tau)
        with mp.workdps(dps):
            tau = tau if isinstance(tau, mp.mpf) else mp.mpf(tau)  # an mpf is kept exactly
            if which == "phi_osc":
                coef = self._osc
            elif which == "phi_da" or g == 0:
                coef = self._da
            else:  # linear combination of the coefficients: one basis evaluation
                g = mp.mpf(g)
                coef = tuple(a + g * b for a, b in zip(self._da, self._osc, strict=True))
            return +self._combine(coef, tau, derivative)

    def phi_da(self, tau, derivative=False):
        """φ_δα̂(τ) (or its derivative)."""
        return self.value("phi_da", tau, derivative=derivative)

    def phi_osc(self, tau, derivative=False):
        """φ_osc(τ) (or its derivative)."""
        return self.value("phi_osc", tau, derivative=derivative)

    def psi(self, tau, gamma, derivative=False):
        """ψ̃(τ) = φ_δα̂ + γ φ_osc (or its derivative)."""
        return self.value("psi", tau, gamma=gamma, derivative=derivative)

    def evaluate(
        self, taus, which: str = "psi", *, gamma=0, derivative=False, method="closed"
    ) -> np.ndarray:
        """Evaluate on a grid of τ (float64 result).

        ``method="closed"`` evaluates the closed form at every point, each at its own precision
        :meth:`eval_dps`. ``method="ode"`` integrates the equation once with mpmath's Taylor
        method (``odefun``) at ``digits + 10`` digits from the closed form's data at −τ_i and
        samples it (no cancellation: the Taylor steps are local); points must be ≥ −τ_i.
        """
        which = as_choice("which", which, _WHICH)
        method = as_choice("method", method, ("closed", "ode"))
        g = as_finite("gamma", gamma)
        taus = np.asarray(taus, dtype=float)
        if not np.all(np.isfinite(taus)):
            raise ParameterError("taus must be finite numbers")
        if method == "closed":
            flat = [
                float(self.value(which, t, gamma=g, derivative=derivative)) for t in taus.ravel()
            ]
            return np.array(flat).reshape(taus.shape)
        if taus.size and taus.min() < -self.tau_i:
            raise ParameterError(f"taus must be >= -tau_i = {-self.tau_i:g} for method='ode'")
        wd, wo = {"phi_da": (1, 0), "phi_osc": (0, 1), "psi": (1, g)}[which]
        with mp.workdps(self.coef_dps):
            y0 = wd * self.y0 + wo
            dy0 = wd * self.dy0
        f = solve_mpmath(wd * self.c, self.tau0, y0, dy0, dps=self.digits + 10)
        k = 1 if derivative else 0
        order = np.argsort(taus.ravel())
        out = np.empty(taus.size)
        for i in order:
            out[i] = float(f(taus.ravel()[i])[k])
        return out.reshape(taus.shape)

    def residual(self, which: str, tau, *, gamma=0):
        """ODE residual ψ'' + τ²ψ − c_eff of the closed form at τ (ψ'' by mpmath ``diff``).

        Evaluated at :meth:`eval_dps` + 2 ``digits`` working digits (the numerical second
        derivative loses about ``digits`` of them); ``mp.diff`` raises the precision further
        while it differentiates, and the closed form follows it.
        """
        which = as_choice("which", which, _WHICH)
        dps = self.eval_dps(tau) + 2 * self.digits
        ceff = {"phi_osc": 0, "phi_da": self.c, "psi": self.c}[which]
        with mp.workdps(dps):
            tau = tau if isinstance(tau, mp.mpf) else mp.mpf(tau)

            def f(t):  # called by mp.diff at the precision it works at (>= dps)
                return self._value(which, t, gamma, False, max(dps, mp.mp.dps))

            f2 = mp.diff(f, tau, 2)
            return f2 + tau**2 * f(tau) - mp.mpf(ceff)

    def __repr__(self) -> str:
        return (
            f"CriticalSolution(c={self.c!r}, tau_i={self.tau_i!r}, convention={self.convention!r}, "
            f"digits={self.digits}, basis={self.basis!r})"
        )
