"""Parameter validation shared by the API, the CLI and scene files (truss and asymptotics).

Every check raises :class:`ParameterError`, whose message names the parameter, the allowed
range and the value received, e.g. ``beta must be a finite number > 0 (got -1.0)``.
"""

from __future__ import annotations

import math
import numbers

__all__ = [
    "ParameterError",
    "as_finite",
    "as_positive",
    "as_nonnegative",
    "as_in_range",
    "as_int_in_range",
    "as_choice",
]


class ParameterError(ValueError):
    """A parameter outside its allowed range; the message names both."""


def _as_float(name: str, value, allowed: str) -> float:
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
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")
    try:
        if isinstance(value, str):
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
