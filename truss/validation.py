"""Parameter validation shared by the API, the CLI and scene files (truss and asymptotics).

Every check raises :class:`ParameterError`, whose message names the parameter, the allowed
range and the value received, e.g. ``beta must be a finite number > 0 (got -1.0)``.

A string is never a number: ``as_finite("mu0", "0.35")`` raises
``mu0: expected a number, got the string "0.35"`` (scene files and experiment files are typed,
and so is the API). Text that is meant to be read as a number (a command-line value, a part of a
grid specification such as ``"0.1:1:5"``) is marked as such with :class:`NumberText`, which the
checks parse.
"""

from __future__ import annotations

import json
import math
import numbers

__all__ = [
    "ParameterError",
    "NumberText",
    "string_error",
    "as_finite",
    "as_positive",
    "as_nonnegative",
    "as_in_range",
    "as_int_in_range",
    "as_choice",
    "as_positive_in_range",
    "check_scene_types",
    "check_distinct",
    "as_beta",
    "as_l0c",
    "BETA_RANGE",
    "L0C_RANGE",
    "T_OSC_RANGE",
    "RATE_RANGE_T_OSC",
    "MU0_MAX",
    "DALPHA_MAX",
    "PSI_A0_MAX",
    "T_RAMP_MAX_UNLOADINGS",
    "T_RAMP_MIN_T_OSC",
    "TAU_I_MAX",
    "ATOL_MIN",
    "RTOL_RANGE",
    "ATOL_RANGE",
    "ALPHA_MIN",
]

# Physical ranges of the truss parameters, shared by the API, the CLI and scene files (measured
# with the closed forms of truss.statics and single runs of truss.dynamics.simulate):
#
# * beta in [1e-3, 1]: the closed forms of the fold and the pitchfork stay finite down to
#   beta = 1e-300 (a0..a2 and b1 scale with beta), but the equilibrium solve of the start fails
#   (singular Jacobian) below about 1e-8 with dalpha = 1e-3 and below about 1e-16 without an
#   imperfection; 1e-3 keeps five decades of margin (simulate is finite there for |dalpha| <= 1,
#   measured). The loss of the inverted state mu_loss grows with beta (1.47
#   at beta = 1, 2.64 at 2, 10.8 at 10, L0C = 0.655), and for beta >= 1 it is the
#   symmetric fold, not the asymmetric pitchfork, unless L0C >= 2; the equilibrium solves of the
#   statics fail (LinAlgError) for huge beta.
# * L0C in [0.05, 4]: mu_c grows like L0C^2 (6.36 at beta = 1, L0C = 4; 11.2 at L0C = 5, 550 at 20),
#   so above 4 mu_c approaches MU0_MAX (and the unloading time with it); b1 and b4 grow like
#   1/L0C^2 (b1 = 280 at 0.05), and the antisymmetric frequency with them, so the step count of
#   the integrators grows like 1/L0C.
# * t_osc in [0.1, 1000] natural time units (the paper's 9.477).
# * rates |mu'| in [1e-5, 1e3] per t_osc: at 1e-5 the unloading from mu0 = 0.35 to MU_STOP = -1
#   takes 1.35e5 t_osc (one run without the error estimate: 0.06 s on the fast path, 39 s on the
#   reference path, against 4.8 s at 1e-4 and 0.5 s at 1e-3); 1e3 per t_osc unloads through
#   mu_c in well under a thousandth of t_osc, a sudden release faster than any elastic response.
# * mu0 <= 20 (end-shortenings of order one to ten; the unloading time, and so the cost, grows
#   with mu0: the critical rate from mu0 = 10 takes about 50 s, from 0.35 about 2 s; the
#   adiabatic tests start a ramp at mu0 = 12), |dalpha| <= 1
#   (the clamps at alpha (1 +- dalpha/2) stay between alpha/2 and 3 alpha/2; the property tests
#   of the linear model scale dalpha up to 1), psi_a0 <= 1000 (the scenes allow gamma <= 1000
#   with dalpha <= 0.5, the tests use psi_a0 = 30; at 1000 one run takes 0.04 s and max|psi_A|
#   stays finite).
# * t_ramp <= 10 unloading times (mu0 - MU_STOP)/rate of the experiment, and >= 1e-6 t_osc: a
#   shorter ramp is a sudden start to the integrator, and t/t_ramp overflows at 1e-320 (found by
#   the fuzz tests: mu_snap came out inf).
BETA_RANGE: tuple[float, float] = (1e-3, 1.0)
L0C_RANGE: tuple[float, float] = (0.05, 4.0)
T_OSC_RANGE: tuple[float, float] = (0.1, 1000.0)
RATE_RANGE_T_OSC: tuple[float, float] = (1e-5, 1e3)
MU0_MAX: float = 20.0
DALPHA_MAX: float = 1.0
PSI_A0_MAX: float = 1000.0
T_RAMP_MAX_UNLOADINGS: float = 10.0
T_RAMP_MIN_T_OSC: float = 1e-6
#: Smallest absolute tolerance: below it DOP853's first step underflows (atol = 1e-320 fails at
#: t = 0; 1e-30 computes, measured on both paths).
ATOL_MIN: float = 1e-30
#: The integrator tolerances of an experiment, on both paths (closed intervals; SciPy's error
#: norm ``atol + rtol |y|``). ``rtol`` below 1e-15 is refused by the compiled core and raised to
#: ``100 ε`` by SciPy; above 1e-2 (one percent per step) no reported value has a digit left.
RTOL_RANGE: tuple[float, float] = (1e-15, 1e-2)
ATOL_RANGE: tuple[float, float] = (ATOL_MIN, 1e-2)
#: Largest start time τ_i of the critical equation (asymptotics API, CLI and scenes).
TAU_I_MAX: float = 30.0
#: Smallest clamp angle α (radians) of the exact truss: below about 1e-3 its equilibrium solve
#: no longer converges at the paper's β, L0C and μ = 0.35 (residual 1e-10 after 50 Newton steps
#: at 7e-4, 5e-4 at 1e-10, measured with ``vmtruss statics --alpha`` and ``simulate --model
#: exact``), and below about 1e-77 α⁴ underflows (ZeroDivisionError at 1e-320).
ALPHA_MIN: float = 1e-3


class ParameterError(ValueError):
    """A parameter outside its allowed range; the message names both."""


class NumberText(str):
    """Text to be read as a number: a command-line value or a part of a grid specification.

    The checks of this module refuse a plain string where a number belongs (see
    :func:`string_error`) and parse a ``NumberText``, so ``as_positive("--rate",
    NumberText("0.1"))`` is 0.1 and ``as_positive("--rate", NumberText("abc"))`` raises
    ``--rate must be a finite number > 0 (got 'abc')``.
    """

    __slots__ = ()


def string_error(name: str, value: str) -> ParameterError:
    """The error of a string given where a number belongs, e.g.
    ``mu0: expected a number, got the string "0.35"``."""
    return ParameterError(
        f"{name}: expected a number, got the string {json.dumps(value, ensure_ascii=False)}"
    )


def _as_float(name: str, value, allowed: str) -> float:
    if isinstance(value, str) and not isinstance(value, NumberText):
        raise string_error(name, value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real | str):
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be {allowed} (got {value!r})") from None
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")
    return x


def as_finite(name: str, value) -> float:
    """Return ``value`` as a float, or raise if it is not a finite real number."""
    return _as_float(name, value, "a finite number")


def as_positive(name: str, value) -> float:
    """Return ``value`` as a float > 0, or raise naming ``name``."""
    allowed = "a finite number > 0"
    x = _as_float(name, value, allowed)
    if not x > 0:
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")
    return x


def as_nonnegative(name: str, value) -> float:
    """Return ``value`` as a float >= 0, or raise naming ``name``."""
    allowed = "a finite number >= 0"
    x = _as_float(name, value, allowed)
    if not x >= 0:
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")
    return x


def _interval(lo, hi, lo_open, hi_open) -> str:
    left = "(" if lo_open else "["
    right = ")" if hi_open else "]"
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    return f"{left}{lo_s}, {hi_s}{right}"


def as_in_range(
    name: str,
    value,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """Return ``value`` as a float inside the interval, or raise naming ``name`` and the interval.

    ``None`` bounds are unbounded; ``lo_open``/``hi_open`` exclude the end point.
    """
    allowed = (
        f"a finite number in {_interval(lo, hi, lo_open or lo is None, hi_open or hi is None)}"
    )
    x = _as_float(name, value, allowed)
    if lo is not None and (x < lo or (lo_open and x == lo)):
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")
    if hi is not None and (x > hi or (hi_open and x == hi)):
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")
    return x


def as_int_in_range(name: str, value, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``value`` as an int in ``[lo, hi]``, or raise naming ``name``."""
    allowed = f"an integer in {_interval(lo, hi, lo is None, hi is None)}"
    if isinstance(value, str) and not isinstance(value, NumberText):
        raise string_error(name, value)
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")
    try:
        if isinstance(value, NumberText):
            n = int(value.strip())
        elif isinstance(value, numbers.Integral):
            n = int(value)
        elif isinstance(value, numbers.Real) and float(value).is_integer():
            n = int(value)
        else:
            raise ValueError
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be {allowed} (got {value!r})") from None
    if (lo is not None and n < lo) or (hi is not None and n > hi):
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")
    return n


def as_choice(name: str, value, choices) -> str:
    """Return ``value`` if it is one of ``choices`` (strings), or raise listing them."""
    choices = tuple(choices)
    if value not in choices:
        raise ParameterError(
            f"{name} must be one of {', '.join(map(repr, choices))} (got {value!r})"
        )
    return value


def as_positive_in_range(name: str, value, lo: float, hi: float, *, lo_open: bool = False) -> float:
    """``value`` > 0 (checked first, with the message of :func:`as_positive`) and inside
    ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``), or raise naming ``name`` and the interval."""
    x = as_positive(name, value)
    if x < lo or (lo_open and x == lo) or x > hi:
        raise ParameterError(
            f"{name} must be a finite number in {_interval(lo, hi, lo_open, False)} (got {value!r})"
        )
    return x


def as_beta(name: str, value) -> float:
    """beta in [1e-3, 1] (see :data:`BETA_RANGE`), or raise naming ``name``."""
    return as_positive_in_range(name, value, *BETA_RANGE)


def as_l0c(name: str, value) -> float:
    """L0C in [0.05, 4] (see :data:`L0C_RANGE`), or raise naming ``name``."""
    return as_positive_in_range(name, value, *L0C_RANGE)


def _is_number(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def check_scene_types(table: dict, defaults: dict, prefix: str) -> None:
    """Scene files are typed (TOML): a key whose default is a number (or a list of numbers)
    must hold a number (or numbers), not a string such as ``"0.3"``; raise naming
    ``prefix.key`` (:func:`string_error`). (The range checks of this module refuse strings too,
    for keys whose default is not a number.)"""
    sep = "" if prefix.endswith(".") else "."
    for key, value in table.items():
        default = defaults.get(key)
        name = f"{prefix}{sep}{key}"
        if _is_number(default) and isinstance(value, str):
            raise string_error(name, value)
        if isinstance(default, list | tuple) and default and all(map(_is_number, default)):
            items = value if isinstance(value, list | tuple) else [value]
            for i, x in enumerate(items):
                if isinstance(x, str):
                    raise string_error(f"{name}[{i}]", x)


def check_distinct(name: str, values) -> list:
    """``values`` without repeats, or raise naming ``name`` and the repeated value."""
    seen = set()
    for i, x in enumerate(values):
        if x in seen:
            raise ParameterError(f"{name}[{i}] repeats the value {x!r} (values must be distinct)")
        seen.add(x)
    return list(values)
