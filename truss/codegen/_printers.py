"""Code printers: SymPy expressions -> Python (math/numpy) and C++17 source text.

Small integer powers are printed as products (``x*x``), which is exact and faster than
``pow`` in both languages; rationals are printed as exact quotients of integers.
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.cxx import CXX17CodePrinter
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.pycode import PythonCodePrinter

__all__ = ["python_printer", "numpy_printer", "cxx_printer"]


def _power(printer, expr, mul: str = "*"):
    base, exp = expr.as_base_exp()
    if exp.is_Integer and 2 <= abs(int(exp)) <= 4:
        b = printer.parenthesize(base, sp.printing.precedence.PRECEDENCE["Mul"] + 1)
        prod = mul.join([b] * abs(int(exp)))
        return f"({prod})" if int(exp) > 0 else f"(1.0/({prod}))"
    return None


class _Py(PythonCodePrinter):
    def _print_Pow(self, expr, rational=False):
        out = _power(self, expr)
        return out if out is not None else super()._print_Pow(expr, rational=rational)

    def _print_Rational(self, expr):
        return f"({expr.p}/{expr.q})"

    def _print_Half(self, expr):
        return "0.5"


class _Np(NumPyPrinter):
    def _print_Pow(self, expr, rational=False):
        out = _power(self, expr)
        return out if out is not None else super()._print_Pow(expr, rational=rational)

    def _print_Rational(self, expr):
        return f"({expr.p}/{expr.q})"

    def _print_Half(self, expr):
        return "0.5"


class _Cxx(CXX17CodePrinter):
    def _print_Pow(self, expr):
        out = _power(self, expr)
        return out if out is not None else super()._print_Pow(expr)

    def _print_Rational(self, expr):
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Half(self, expr):
        return "0.5"

    def _print_Pi(self, expr):
        return "3.141592653589793238462643383279502884"


def python_printer():
    return _Py({"fully_qualified_modules": True, "standard": "python3"})


def numpy_printer():
    return _Np({"fully_qualified_modules": True})


def cxx_printer():
    return _Cxx()
