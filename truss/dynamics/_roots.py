"""Every zero of ``rate ↦ min f``: a resolved scan on the compiled core, polished roots.

``min f`` (the minimum of ``f = b1 − b2 μ + b3 ψ_S²`` over the symmetric trajectory up to the
snap, :func:`truss.dynamics.min_f`) is negative for slow unloading and positive for fast. With a
start-up oscillation (protocols ``"rest"``, ``"slow-manifold"``, ``"ramp"``) it is not monotone:
the oscillation's phase at the approach to μ_c, ``(1/r) ∫ ω dμ``, turns once per step
``Δ(1/r) = 2π / ∫ ω dμ`` of the inverse rate, and ``min f`` can cross zero several times. The
scan is therefore uniform in ``1/r`` with :data:`POINTS_PER_TURN` points per turn (bounding
``∫ ω dμ`` above by ``ω_max (μ0 − μ_loss)``, ``ω_max`` the fastest mode at μ0); the adiabatic
start has no start-up oscillation and is scanned on :data:`ADIABATIC_POINTS` points. Each sign
change is then polished by Brent's method on the reference path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .. import statics
from ._fast import run_fast_batch

__all__ = ["Scan", "scan_min_f", "polish", "POINTS_PER_TURN", "ADIABATIC_POINTS"]

#: Scan points per turn of the start-up oscillation's phase (protocols with one).
POINTS_PER_TURN: int = 24
#: Scan points of the adiabatic protocol (no start-up oscillation: min f is smooth in the rate).
ADIABATIC_POINTS: int = 48
#: Upper bound of the number of scan points.
MAX_POINTS: int = 4000


@dataclass(frozen=True)
class Scan:
    """``min f`` on a grid of rates (natural time).

    Attributes
    ----------
    rates : ndarray
        Increasing rates (per natural time).
    min_f : ndarray
        ``min f`` at each rate (compiled core, the experiment's tolerances).
    step_inverse_rate : float
        The grid step in ``1/r`` (natural time units); 0 for a log-spaced (adiabatic) grid.
    """

    rates: np.ndarray
    min_f: np.ndarray
    step_inverse_rate: float

    def brackets(self) -> list[tuple[float, float]]:
        """Adjacent grid rates between which ``min f`` changes sign."""
        s = np.signbit(self.min_f)
        idx = np.nonzero(s[:-1] != s[1:])[0]
        return [(float(self.rates[i]), float(self.rates[i + 1])) for i in idx]


def _grid(perfect, lo: float, hi: float, points_per_turn: int) -> tuple[np.ndarray, float]:
    if perfect.protocol == "adiabatic":
        n = ADIABATIC_POINTS * points_per_turn // POINTS_PER_TURN
        return np.geomspace(lo, hi, n), 0.0
    eq = statics.equilibrium(perfect.mu0, model=perfect.model, beta=perfect.beta, l0c=perfect.l0c)
    omega_max = max(m.omega for m in eq.modes if m.omega)
    mu_loss, _ = statics.loss_of_inverted_state(perfect.coefficients)
    step = 2 * np.pi / (points_per_turn * omega_max * (perfect.mu0 - mu_loss))
    n = int(np.clip(np.ceil((1 / lo - 1 / hi) / step) + 1, 16, MAX_POINTS))
    inv = np.linspace(1 / hi, 1 / lo, n)
    return np.sort(1.0 / inv), float((1 / lo - 1 / hi) / (n - 1))


def scan_min_f(perfect, lo: float, hi: float, *, points_per_turn: int = POINTS_PER_TURN) -> Scan:
    """``min f`` over rates in ``[lo, hi]`` (per natural time) for the perfect experiment.

    ``perfect`` is a natural-time :class:`~truss.dynamics.Experiment` with δα̂ = ψ_A⁰ = 0 and the
    window ``"to-snap"``; the runs go through the compiled batch on every core.
    """
    rates, step = _grid(perfect, lo, hi, points_per_turn)
    out = run_fast_batch(perfect, rate=rates)
    return Scan(rates, np.asarray(out["f_min"], dtype=float), step)


def polish(m, a: float, b: float, *, xtol: float, widen: float = 0.0) -> float:
    """The zero of ``m`` between ``a < b`` (Brent, absolute tolerance ``xtol``).

    If ``m`` has the same sign at both ends (the scan and ``m`` disagree within their
    tolerances, possible only when the zero is close to an end), the bracket is widened by
    ``widen`` on each side, once.
    """
    ma, mb = m(a), m(b)
    if np.signbit(ma) == np.signbit(mb) and widen > 0:
        a, b = max(a - widen, 0.5 * a), b + widen
        ma, mb = m(a), m(b)
    if np.signbit(ma) == np.signbit(mb):
        raise RuntimeError(
            f"min f has the same sign at the bracket ends {a:.6g} and {b:.6g} per natural time "
            f"({ma:.3g}, {mb:.3g}); the scan missed a pair of close roots"
        )
    return float(brentq(m, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=200))
