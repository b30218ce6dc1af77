"""Measurements on sampled signals: refined extrema and oscillation amplitudes."""

from __future__ import annotations

import numpy as np

__all__ = ["abs_max", "disagreement", "half_peak_to_peak", "ripple", "ripple_period"]


def _refine(t, y, i):
    """Vertex of the parabola through samples i-1, i, i+1 (falls back to the sample)."""
    if i <= 0 or i >= len(t) - 1:
        return float(t[i]), float(y[i])
    t0, t1, t2 = t[i - 1], t[i], t[i + 1]
    y0, y1, y2 = y[i - 1], y[i], y[i + 1]
    # Newton divided differences of the interpolating parabola
    d1 = (y1 - y0) / (t1 - t0)
    d2 = ((y2 - y1) / (t2 - t1) - d1) / (t2 - t0)
    if d2 == 0.0:
        return float(t1), float(y1)
    tv = 0.5 * (t0 + t1) - d1 / (2 * d2)
    if not (t0 <= tv <= t2):
        return float(t1), float(y1)
    yv = y0 + d1 * (tv - t0) + d2 * (tv - t0) * (tv - t1)
    return float(tv), float(yv)


def abs_max(t, y, t_lo, t_hi):
    """max |y| on [t_lo, t_hi] with parabolic refinement of the sampled extremum.

    Returns ``(t_max, |y|_max, y(t_max))``.
    """
    t = np.asarray(t)
    y = np.asarray(y)
    sel = np.nonzero((t >= t_lo) & (t <= t_hi))[0]
    if sel.size == 0:
        raise ValueError("empty window")
    i = int(sel[np.argmax(np.abs(y[sel]))])
    tv, yv = _refine(t, y, i)
    if abs(yv) < abs(y[i]):  # refinement must not lower the sampled extremum
        tv, yv = float(t[i]), float(y[i])
    return tv, abs(yv), yv


def half_peak_to_peak(t, y, t_lo, t_hi):
    """Half of (max − min) of y on [t_lo, t_hi] (extrema refined by parabolas)."""
    t = np.asarray(t)
    y = np.asarray(y)
    sel = np.nonzero((t >= t_lo) & (t <= t_hi))[0]
    if sel.size == 0:
        raise ValueError("empty window")
    imax = int(sel[np.argmax(y[sel])])
    imin = int(sel[np.argmin(y[sel])])
    ymax = max(_refine(t, y, imax)[1], y[imax])
    ymin = min(_refine(t, y, imin)[1], y[imin])
    return 0.5 * float(ymax - ymin)


def ripple(t, y, t0, half_width, degree: int = 4) -> float:
    """Largest deviation of the samples of y within ``t0 ± half_width`` from their least-squares
    polynomial of ``degree`` (numpy.polynomial): the amplitude of the content faster than the
    window, e.g. the high modes a sudden start excites (0 with fewer than degree + 3 samples)."""
    t = np.asarray(t)
    y = np.asarray(y)
    sel = np.nonzero(np.abs(t - t0) <= half_width)[0]
    if sel.size < degree + 3:
        return 0.0
    x = t[sel] - t0
    fit = np.polynomial.Polynomial.fit(x, y[sel], degree)
    return float(np.max(np.abs(y[sel] - fit(x))))


def ripple_period(t, y, t0, half_width, degree: int = 4) -> float | None:
    """Mean period of the content of y faster than the window ``t0 ± half_width``: twice the
    window's length over the number of sign changes of the samples' deviation from their
    least-squares polynomial of ``degree`` (units of t; None with fewer than two changes or
    fewer than degree + 3 samples)."""
    t = np.asarray(t)
    y = np.asarray(y)
    sel = np.nonzero(np.abs(t - t0) <= half_width)[0]
    if sel.size < degree + 3:
        return None
    x = t[sel] - t0
    res = y[sel] - np.polynomial.Polynomial.fit(x, y[sel], degree)(x)
    changes = int(np.count_nonzero(np.signbit(res[1:]) != np.signbit(res[:-1])))
    if changes < 2:
        return None
    return float(2.0 * (x[-1] - x[0]) / changes)


def disagreement(t_a, y_a, t_b, y_b, centers, half_width) -> float:
    """Largest ``|y_a − y_b|`` at the samples of ``a`` within ``± half_width`` of any of the
    instants ``centers``, ``y_b`` interpolated linearly at those times: how far two runs of the
    same signal (e.g. at Δt and Δt/2) are apart near their extremes (0 without samples)."""
    t_a = np.asarray(t_a)
    y_a = np.asarray(y_a)
    near = np.zeros(t_a.shape, dtype=bool)
    for c in centers:
        near |= np.abs(t_a - c) <= half_width
    if not near.any():
        return 0.0
    return float(np.max(np.abs(y_a[near] - np.interp(t_a[near], t_b, y_b))))
