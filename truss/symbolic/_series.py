"""Truncated power series in one small parameter, built by composition.

A series is a tuple ``(c0, c1, ..., cN)`` of SymPy expressions: the Taylor coefficients in the
small parameter (here the clamp angle α) up to order N. Elementary functions are composed with
their Maclaurin/Taylor expansions about the constant term, which is much faster and more
predictable than ``sympy.series`` on the nested expression (no blanket ``simplify``: every
coefficient is only ``expand``-ed, and ``cancel``-led where a rational function of the
parameters appears).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import sympy as sp

__all__ = [
    "Series",
    "const",
    "from_poly",
    "add",
    "sub",
    "mul",
    "scale",
    "compose",
    "inv",
    "sqrt",
    "tan",
    "sec",
    "atan",
    "coefficient",
]

Series = tuple


def _clean(expr):
    return sp.expand(expr)


def const(value, order: int) -> Series:
    """The series of a quantity that does not depend on the small parameter."""
    return (sp.sympify(value),) + (sp.S.Zero,) * order


def from_poly(expr, eps: sp.Symbol, order: int) -> Series:
    """Coefficients of a polynomial (in ``eps``) expression, truncated at ``order``."""
    poly = sp.Poly(sp.expand(expr), eps)
    coeffs = [sp.S.Zero] * (order + 1)
    for (power,), c in poly.terms():
        if power <= order:
            coeffs[power] = c
    return tuple(coeffs)


def add(a: Series, b: Series) -> Series:
    return tuple(_clean(x + y) for x, y in zip(a, b, strict=True))


def sub(a: Series, b: Series) -> Series:
    return tuple(_clean(x - y) for x, y in zip(a, b, strict=True))


def scale(a: Series, factor) -> Series:
    return tuple(_clean(factor * x) for x in a)


def mul(a: Series, b: Series) -> Series:
    n = len(a)
    out = []
    for k in range(n):
        out.append(_clean(sum((a[i] * b[k - i] for i in range(k + 1)), sp.S.Zero)))
    return tuple(out)


def _power_terms(u: Series, nmax: int) -> list[Series]:
    """[u^0, u^1, ..., u^nmax] for a series u with zero constant term."""
    n = len(u)
    powers = [const(1, n - 1)]
    for _ in range(nmax):
        powers.append(mul(powers[-1], u))
    return powers


def compose(a: Series, derivative: Callable[[int, sp.Expr], sp.Expr]) -> Series:
    """f(a) for a function given by ``derivative(n, x0) = f^(n)(x0)``, expanded about a[0]."""
    order = len(a) - 1
    x0 = a[0]
    u = (sp.S.Zero,) + tuple(a[1:])
    powers = _power_terms(u, order)
    out = [sp.S.Zero] * (order + 1)
    for n, p in enumerate(powers):
        c = sp.cancel(derivative(n, x0) / sp.factorial(n))
        if c == 0:
            continue
        for k in range(order + 1):
            if p[k] != 0:
                out[k] += c * p[k]
    return tuple(_clean(x) for x in out)


def _derivatives_of(fun: Callable[[sp.Expr], sp.Expr]):
    x = sp.Dummy("x")
    cache = [fun(x)]

    def derivative(n: int, x0):
        while len(cache) <= n:
            cache.append(sp.diff(cache[-1], x))
        return cache[n].subs(x, x0)

    return derivative


def inv(a: Series) -> Series:
    """1/a (requires a nonzero constant term)."""
    if a[0] == 0:
        raise ZeroDivisionError("series with a zero constant term has no inverse")
    return compose(a, lambda n, x0: (-1) ** n * sp.factorial(n) / x0 ** (n + 1))


def sqrt(a: Series) -> Series:
    """sqrt(a) about a positive constant term."""
    return compose(a, _derivatives_of(sp.sqrt))


def tan(a: Series) -> Series:
    return compose(a, _derivatives_of(sp.tan))


def sec(a: Series) -> Series:
    return compose(a, _derivatives_of(sp.sec))


def atan(a: Series) -> Series:
    return compose(a, _derivatives_of(sp.atan))


def coefficient(a: Series, k: int):
    """The coefficient of eps**k."""
    return a[k]


def to_expr(a: Sequence, eps: sp.Symbol):
    """The truncated series as a polynomial expression in ``eps``."""
    return sum((c * eps**k for k, c in enumerate(a)), sp.S.Zero)
