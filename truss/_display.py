"""Readable text of result objects: short multi-line summaries with units and error estimates.

Used by the ``__repr__`` of the result classes so that a result printed in a session shows its
headline values, their units and their estimated errors, never whole arrays.
"""

from __future__ import annotations

import math

__all__ = ["block", "number", "per_time"]


def number(value, error=None, digits: int = 7) -> str:
    """``value`` to ``digits`` significant digits, with ``± error`` (2 digits) when given."""
    if value is None:
        return "—"
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    if not math.isfinite(value):
        return str(value)
    text = f"{value:.{digits}g}"
    if error is not None and math.isfinite(error):
        text += f" ± {error:.2g}"
    return text


def per_time(time_unit: str, power: int = 1) -> str:
    """The unit of a rate (``power=1``) or of a second derivative in time (``power=2``)."""
    unit = "t_osc" if time_unit == "t_osc" else "natural time"
    return f"per {unit}" + ("²" if power == 2 else "")


def block(title: str, rows) -> str:
    """A title line and indented ``label  value`` rows (labels aligned); ``None`` rows skipped."""
    rows = [r for r in rows if r is not None]
    width = max((len(label) for label, _ in rows), default=0)
    return "\n".join([title] + [f"  {label:<{width}}  {text}" for label, text in rows])
