"""Working-precision policy for the closed forms (mpmath).

The closed forms are built from hypergeometric series (D_ν through ₁F₁ of argument ±iτ², the
real basis through ₀F₁ and ₁F₂ of argument −τ⁴/16). For real τ these series have terms as large
as ~exp(τ²) (resp. exp(τ²/2)) while their sum is O(1): about τ²/ln 10 decimal digits cancel. The
working precision is therefore the requested number of digits, plus a fixed guard, plus
``ceil(τ²/ln 10)``. mpmath may switch to asymptotic expansions for large arguments; the extra
digits then cost a little time but never accuracy. Every public routine can confirm its result
at a second, higher precision (see :func:`confirm`).
"""

from __future__ import annotations

import math

import mpmath as mp

from truss.validation import as_int_in_range

__all__ = [
    "MIN_DIGITS",
    "MAX_DIGITS",
    "GUARD_DIGITS",
    "cancellation_digits",
    "working_dps",
    "check_digits",
    "confirm",
]

#: Lowest accepted target precision (decimal digits): float64's 53 bits are 15.95 digits.
MIN_DIGITS = 15
#: Highest accepted target precision (decimal digits).
MAX_DIGITS = 1000
#: Guard digits added on top of the target and of the cancellation estimate.
GUARD_DIGITS = 10


def check_digits(digits) -> int:
    """Validate a target precision in decimal digits (``MIN_DIGITS`` .. ``MAX_DIGITS``)."""
    return as_int_in_range("digits", digits, MIN_DIGITS, MAX_DIGITS)


def cancellation_digits(tau_abs: float) -> int:
    """Decimal digits lost to cancellation when evaluating the basis at |τ| = ``tau_abs``.

    The estimate is ``ceil(τ²/ln 10)``: the largest term of the ₁F₁ series of D_{−1/2}((±1+i)τ)
    is ~exp(τ²) while the sum is O(1).
    """
    t = float(abs(tau_abs))
    return int(math.ceil(t * t / math.log(10.0)))


def working_dps(digits: int, tau_abs: float) -> int:
    """mpmath working precision (decimal digits) for ``digits`` correct digits at |τ|."""
    return int(digits) + GUARD_DIGITS + cancellation_digits(tau_abs)


def confirm(compute, digits: int, *, extra: int = 10, what: str = "result"):
    """Evaluate ``compute(digits)`` at ``digits`` and ``digits + extra`` and compare.

    ``compute`` must return an mpmath number or a tuple/list of them. The two evaluations must
    agree to ``10**-digits`` relative to max(1, |value|); otherwise a :class:`ArithmeticError`
    names the discrepancy (it means the precision policy is insufficient, never silently).

    Returns
    -------
    value, discrepancy
        The higher-precision value and the largest observed relative difference (float).
    """
    lo = compute(digits)
    hi = compute(digits + extra)
    lo_t = lo if isinstance(lo, tuple | list) else (lo,)
    hi_t = hi if isinstance(hi, tuple | list) else (hi,)
    worst = 0.0
    with mp.workdps(digits + extra):  # the comparison's own precision, not the ambient one
        for a, b in zip(lo_t, hi_t, strict=True):
            scale = max(1.0, float(abs(b)))
            worst = max(worst, float(abs(a - b)) / scale)
    if not worst <= 10.0 ** (-digits):
        raise ArithmeticError(
            f"{what}: evaluations at {digits} and {digits + extra} digits differ by "
            f"{mp.nstr(worst, 3)} (> 1e-{digits}); the precision policy is insufficient"
        )
    return hi, worst
