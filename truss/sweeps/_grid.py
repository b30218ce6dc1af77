"""Parsing and validation of sweep grids (one 1-D axis per swept parameter)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import NumberText, ParameterError, as_finite, as_int_in_range

__all__ = ["parse_grid", "grid_spec", "GridSpec", "as_axis", "phase_grid", "MAX_AXIS"]

#: Most points of one axis given as a range.
MAX_AXIS: int = 10_000_000


@dataclass(frozen=True)
class GridSpec:
    """A validated grid specification, not yet built (its :attr:`size` is known first).

    Attributes
    ----------
    text : str
        The specification as given.
    size : int
        Number of points.
    """

    text: str
    size: int
    _range: tuple | None = None
    _values: tuple | None = None

    def values(self) -> np.ndarray:
        """The grid's points (a float array of :attr:`size` values)."""
        if self._values is not None:
            return np.array(self._values, dtype=float)
        lo, hi, n, log = self._range
        return np.geomspace(lo, hi, n) if log else np.linspace(lo, hi, n)


def grid_spec(text: str, name: str) -> GridSpec:
    """Validate a grid specification without building it (see :func:`parse_grid`).

    Raises
    ------
    ParameterError
        Naming ``name`` and the accepted forms.
    """
    forms = "a list 'a,b,c', a range 'lo:hi:n' or a log range 'lo:hi:n:log'"
    text = str(text).strip()
    if not text:
        raise ParameterError(f"{name} must be {forms} (got an empty string)")
    if ":" in text:
        parts = text.split(":")
        if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] not in ("log", "lin")):
            raise ParameterError(f"{name} must be {forms} (got {text!r})")
        lo = as_finite(f"{name} (range start)", NumberText(parts[0]))
        hi = as_finite(f"{name} (range end)", NumberText(parts[1]))
        n = as_int_in_range(f"{name} (number of points)", NumberText(parts[2]), 1, MAX_AXIS)
        log = len(parts) == 4 and parts[3] == "log"
        if log and not (lo > 0 and hi > 0):
            raise ParameterError(f"{name}: a log range needs lo, hi > 0 (got {text!r})")
        return GridSpec(text, n, _range=(lo, hi, n, log))
    values = tuple(as_finite(name, NumberText(p)) for p in text.split(","))
    return GridSpec(text, len(values), _values=values)


def parse_grid(text: str, name: str) -> np.ndarray:
    """Parse a grid specification.

    Accepted forms: a comma-separated list ``"0.1,0.5,1"``; a linear range ``"lo:hi:n"``; a
    logarithmic range ``"lo:hi:n:log"`` (``lo, hi > 0``). ``n`` is the number of points,
    end points included (at most :data:`MAX_AXIS`).

    Raises
    ------
    ParameterError
        Naming ``name`` and the accepted forms.
    """
    return grid_spec(text, name).values()


def as_axis(name: str, values, *, positive: bool = False, nonnegative: bool = False) -> np.ndarray:
    """A validated 1-D float axis (scalars become length-1 axes; no duplicates, finite)."""
    try:
        a = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be a number or a sequence of numbers (got {values!r})"
        ) from None
    if a.ndim != 1 or a.size == 0:
        raise ParameterError(f"{name} must be a scalar or a non-empty 1-D sequence")
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{name} must be finite (got {float(a[~np.isfinite(a)][0])!r})")
    if positive and not np.all(a > 0):
        raise ParameterError(f"{name} must be a finite number > 0 (got {float(a[~(a > 0)][0])!r})")
    if nonnegative and not np.all(a >= 0):
        raise ParameterError(
            f"{name} must be a finite number >= 0 (got {float(a[~(a >= 0)][0])!r})"
        )
    if np.unique(a).size != a.size:
        raise ParameterError(f"{name} must not contain duplicate values")
    return a


def phase_grid(nphase: int) -> np.ndarray:
    """``nphase`` equally spaced phases in ``[0, 2π)`` (radians)."""
    nphase = as_int_in_range("nphase", nphase, 1, 1_000_000)
    return np.linspace(0.0, 2.0 * math.pi, nphase, endpoint=False)
