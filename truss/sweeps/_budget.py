"""Size budget of a sweep: its points and memory are estimated before anything is allocated.

A sweep's grid is the product of its axes, so a few short options can ask for 10¹² points.
Every entry point checks the number of points against a budget before it builds the grid's
arrays or a store: by default :data:`MAX_POINTS` (10⁷ truss points, about
:data:`BYTES_PER_POINT` bytes each in memory, 2 GB for the finished dataset; 10⁵ rod points, a
day of one core), raised with ``max_points=`` (``--max-points`` on the command line).
"""

from __future__ import annotations

import math

from ..validation import ParameterError, as_int_in_range

__all__ = ["MAX_POINTS", "BYTES_PER_POINT", "MAX_POINTS_LIMIT", "check_size", "format_bytes"]

#: Default budget of points per sweep, per model family.
MAX_POINTS: dict[str, int] = {"truss": 10_000_000, "rod": 100_000}
#: Largest budget that can be asked for.
MAX_POINTS_LIMIT: int = 10**15
#: Memory of one point of the finished dataset (about 20 float64 variables, the status and a
#: message reference), an upper estimate for both families.
BYTES_PER_POINT: int = 200


def format_bytes(n: float) -> str:
    """``n`` bytes in the largest unit that keeps the number >= 1 (``"2 GB"``, ``"200 TB"``)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if n < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000
    raise AssertionError("unreachable")


def check_size(model: str, sizes: dict, max_points=None, *, option: str = "max_points") -> int:
    """Refuse a sweep of more points than the budget; returns the number of points.

    Parameters
    ----------
    model : {"truss", "rod"}
        The model family (its default budget, :data:`MAX_POINTS`).
    sizes : dict
        ``{axis name: number of values}`` (e.g. ``{"rates": 10**7, "phases": 10**5}``), as the
        user named them.
    max_points : int, optional
        The budget (default :data:`MAX_POINTS` of ``model``), 1 to :data:`MAX_POINTS_LIMIT`.
    option : str
        How the budget is named in the message (``"--max-points"`` on the command line).

    Raises
    ------
    ParameterError
        One line with the number of points, how they arise, the memory estimate, the budget
        and how to allow more.
    """
    if max_points is None:
        budget = MAX_POINTS[model]
    else:
        budget = as_int_in_range(option, max_points, 1, MAX_POINTS_LIMIT)
    n = math.prod(int(v) for v in sizes.values())
    if n > budget:
        how = " x ".join(f"{int(v)} {k}" for k, v in sizes.items())
        allow = (
            f"pass {option} {n} to run it, or use coarser grids"
            if n <= MAX_POINTS_LIMIT
            else f"use coarser grids ({option} is at most {MAX_POINTS_LIMIT:.0e})"
        )
        raise ParameterError(
            f"the sweep has {n:,} points ({how}; about {format_bytes(n * BYTES_PER_POINT)} in "
            f"memory), more than {option} = {budget:,} allows; {allow}"
        )
    return n
