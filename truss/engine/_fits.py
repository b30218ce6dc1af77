"""Power laws fitted to measured errors: ``error ≈ coefficient · x**order``.

A fit is a least-squares line through ``(log x, log error)``; its *envelope* coefficient moves
the line up until every measured point lies on or below it, so the law bounds the data it was
fitted on (the engine uses the envelope; the least-squares coefficient and the scatter are kept
to show how tight the bound is).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["PowerLaw", "fit_power_law"]


@dataclass(frozen=True)
class PowerLaw:
    """``error ≈ coefficient · x**order`` for ``x`` in ``[x_min, x_max]``.

    Attributes
    ----------
    coefficient : float
        The envelope coefficient (every fitted point lies on or below the law).
    order : float
        The fitted exponent.
    coefficient_lsq : float
        The least-squares coefficient.
    scatter : float
        Largest ratio of the envelope to a measured point, i.e. how much the bound can
        overestimate (1 for a perfect power law).
    x_min, x_max : float
        The range of ``x`` it was fitted on.
    n_points : int
        Number of measured points.
    indicator : str
        What ``x`` is (e.g. ``"alpha"``, ``"max_abs_psi_a"``, ``"rtol"``).
    """

    coefficient: float
    order: float
    coefficient_lsq: float
    scatter: float
    x_min: float
    x_max: float
    n_points: int
    indicator: str

    def __call__(self, x):
        """The bound at ``x`` (same shape as ``x``)."""
        return self.coefficient * np.asarray(x, dtype=float) ** self.order

    def inverse(self, error: float) -> float:
        """The ``x`` at which the bound equals ``error``."""
        return (error / self.coefficient) ** (1.0 / self.order)

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> PowerLaw:
        return cls(**d)


def fit_power_law(x, err, indicator: str, *, order: float | None = None, floor: float = 0.0):
    """Fit ``err ≈ C x**order`` (``order`` fitted unless given).

    Points with ``err <= floor`` (round-off level) or non-finite values are left out.

    Returns
    -------
    PowerLaw

    Raises
    ------
    ValueError
        With fewer than two usable points.
    """
    x = np.asarray(x, dtype=float).ravel()
    err = np.asarray(err, dtype=float).ravel()
    keep = np.isfinite(x) & np.isfinite(err) & (x > 0) & (err > floor)
    x, err = x[keep], err[keep]
    if x.size < 2:
        raise ValueError(f"a power law in {indicator} needs two points above {floor:g}")
    lx, le = np.log(x), np.log(err)
    if order is None:
        order, logc = np.polyfit(lx, le, 1)
    else:
        logc = float(np.mean(le - order * lx))
    resid = le - (logc + order * lx)
    return PowerLaw(
        coefficient=float(math.exp(logc + resid.max())),
        order=float(order),
        coefficient_lsq=float(math.exp(logc)),
        scatter=float(math.exp(resid.max() - resid.min())),
        x_min=float(x.min()),
        x_max=float(x.max()),
        n_points=int(x.size),
        indicator=indicator,
    )
