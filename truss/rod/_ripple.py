"""The unresolved fast content of θ near its extremes: the part of the rod's time-error estimate
that step doubling alone cannot see, and the floor it sets on a requested accuracy.

θ near its maximum carries a ripple from the arch's higher bending modes (periods of a few
hundredths of t*: the 8th to 14th modes of the inverted state at μ0 = 0.35 have periods 0.026 to
0.069 t*). A sudden start or a pulse excites them; after the snap the snap itself does. The
ripple is part of the solution, not an error: its amplitude is the same at every step once it is
resolved (paper's arch, 101 nodes, 0.1 per t*, window "snap": 4.7e-6 rad at Δt = 1.25e-3, 4.2e-6
at 3.1e-4, 4.5e-6 at 1.6e-4; window "through-snap": 3.8e-3 rad, 10 % of θ_max, from Δt = 6.3e-4
down). Its *phase* converges late (Newmark's period error (ωΔt)²/12 accumulates over the run), so
while the phase is off the run's maximum can sit on a different crest of the ripple than the
exact one: an error up to about twice the amplitude that the difference of two maxima can miss
(θ_max of Δt = 1.25e-3 is 6.1e-3 of θ_max off, its difference from Δt = 2.5e-3 is 1.6e-3).

The estimate here compares the two runs' signals, not just their maxima: with ``A`` the ripple
of the finer run (:func:`truss.rod._measure.ripple`) and ``D`` the largest difference of the
two runs near both maxima (:func:`truss.rod._measure.disagreement`), the part added to the
step-doubling estimate is

    ``max(min(2A, 2D), D)``:

``2A`` (or ``D`` if larger) while the runs disagree by more than the ripple (its phase is not
resolved), ``2D`` once they agree better (``D`` falls at the scheme's second order, and the
finer run's error is about ``D/3`` there). It converges with Δt instead of standing at 2A; the
old ``2A`` was a floor no halving could lower.
"""

from __future__ import annotations

import numpy as np

from ._measure import disagreement, ripple, ripple_period
from ._model import RodResult

__all__ = [
    "RIPPLE_HALF_WIDTH",
    "SATURATION",
    "roundoff_theta",
    "unresolved_term",
    "theta_max_part",
    "theta_osc_part",
    "predicted_floor",
    "floor_message",
]

#: Half-width (t*) of the window around an extreme in which the ripple and the runs'
#: disagreement are measured.
RIPPLE_HALF_WIDTH = 0.05
#: The ripple's phase counts as unresolved while the two runs differ near the extreme by at
#: least this share of its amplitude (D ≥ A/2): two equal ripples of a random relative phase
#: differ by 2A|sin(φ/2)|, below A/2 only for 16 % of the phases, while D < A/2 from a
#: converging phase means the finer run's phase error is below about 0.17 rad. Measured after
#: a sudden start (paper's arch, 0.05 and 0.1 per t*, window "snap"): D/A = 1.0-2.5 from Δt =
#: 2.5e-3 to 6.3e-4 t*, 0.57 and 1.0 at 3.1e-4, 0.15 and 0.26 at 1.6e-4.
SATURATION = 0.5


def unresolved_term(amplitude: float, gap: float) -> float:
    """``max(min(2 A, 2 D), D)`` (rad): the unresolved ripple's share of an extreme's time
    error from the ripple amplitude ``A`` and the two runs' disagreement ``D`` near it."""
    return max(min(2.0 * amplitude, 2.0 * gap), gap)


def roundoff_theta(n_nodes: int) -> float:
    """Round-off of θ (rad): an angle of edges of length ℓ = L/(n − 1) from node coordinates of
    O(L), 8 ε_mach / ℓ (θ_max at the initial state moved by 1.2e-16 rad between Δt = 0.0025
    and 0.000625 t* at 101 nodes, against 1.8e-13 from this)."""
    return 8.0 * float(np.finfo(float).eps) * (n_nodes - 1)


def _part(c: RodResult, f: RodResult, t_c: float, t_f: float, t_start: float) -> dict:
    """The ripple, the disagreement and the added term at one extreme (at ``t_c`` in the coarse
    run ``c``, at ``t_f`` in the fine run ``f``). An extreme within one coarse step of
    ``t_start`` = 0 is the initial equilibrium's angle: static, its time error is round-off
    (:func:`roundoff_theta`), and the ripple a start excites is zero there (measured: θ_max at
    1 per t* is θ(0) to 6e-12 at every step, while the ripple within 0.05 t* after the start
    is 3e-3 of it)."""
    amp = ripple(f.t, f.theta, t_f, RIPPLE_HALF_WIDTH)
    gap = disagreement(c.t, c.theta, f.t, f.theta, (t_c, t_f), RIPPLE_HALF_WIDTH)
    static = t_start == 0.0 and max(t_c, t_f) <= c.protocol.dt
    return {
        "amplitude": amp,
        "gap": gap,
        "static": static,
        "saturated": (not static) and gap >= SATURATION * amp,
        "term": roundoff_theta(f.arch.n_nodes) if static else unresolved_term(amp, gap),
        "period": ripple_period(f.t, f.theta, t_f, RIPPLE_HALF_WIDTH),
    }


def theta_max_part(c: RodResult, f: RodResult) -> dict:
    """The unresolved part of θ_max's time error between the runs ``c`` (Δt) and ``f``
    (Δt/2): keys ``amplitude`` (A, rad), ``gap`` (D, rad), ``term`` (rad), ``static`` (the
    maximum is the initial state's), ``saturated`` (D ≥ A/2, :data:`SATURATION`: the
    ripple's phase is not resolved) and ``period`` (the ripple's mean period, t*, or None)."""
    return _part(c, f, c.t_theta_max, f.t_theta_max, f.window[0])


def _extremes(r: RodResult):
    sel = np.nonzero((r.t >= r.osc_window[0]) & (r.t <= r.osc_window[1]))[0]
    if sel.size == 0:
        return None
    return r.t[sel[np.argmax(r.theta[sel])]], r.t[sel[np.argmin(r.theta[sel])]]


def theta_osc_part(c: RodResult, f: RodResult) -> dict:
    """The same for θ_osc (half the peak-to-peak over its window): the larger of the parts at
    its maximum and at its minimum (zeros if the window holds no sample)."""
    ext_c, ext_f = _extremes(c), _extremes(f)
    if ext_c is None or ext_f is None:
        return {"amplitude": 0.0, "gap": 0.0, "term": 0.0}
    parts = [_part(c, f, tc, tf, f.osc_window[0]) for tc, tf in zip(ext_c, ext_f, strict=True)]
    return {k: max(p[k] for p in parts) for k in ("amplitude", "gap", "term")}


def predicted_floor(richardson: float, part: dict, halvings: int) -> tuple[float, float]:
    """The estimate of θ_max's time error (rad) expected after ``halvings`` more halvings, from
    the first pair of runs: its step-doubling part ``richardson`` falls at second order, the
    unresolved part ``part["term"]`` too once the runs agree better than the ripple, and stays
    while they do not (in the measured cases the phase stayed unresolved down to Δt/8 after a
    sudden start). Returns ``(floor, ripple_share)``, both in rad."""
    q = 4.0**-halvings
    rip = part["term"] if part["saturated"] else part["term"] * q
    return richardson * q + rip, rip


def floor_message(accuracy: float, floor: float, theta_max: float, detail: dict) -> str:
    """The refusal of an ``accuracy`` below the reachable floor (relative), with the reason.
    ``detail``: ``part`` (:func:`theta_max_part`), ``ripple_share``, ``richardson`` (rad),
    ``dt`` (first step, t*), ``halvings`` (the controller's most), ``window``."""
    part, rel = detail["part"], floor / theta_max
    allowed = (
        f"accuracy must be in [{rel:.2g}, 0.5] here"
        if rel <= 0.5
        else "no accuracy in (0, 0.5] is reachable here"
    )
    head = (
        f"accuracy = {accuracy:g} is below the floor {rel:.2g} of theta_max reachable from "
        f"dt = {detail['dt']:g} t* in {detail['halvings']} halvings on this mesh and start "
        f"(predicted from the runs at dt and dt/2); {allowed}"
    )
    amp, gap = part["amplitude"], part["gap"]
    if detail["ripple_share"] < 0.5 * floor:
        return (
            f"{head}: the step-doubling estimate of theta_max ({detail['richardson']:.2g} rad), "
            f"falling at second order, stays above the target after {detail['halvings'] - 1} "
            "more halvings. Use a smaller dt or a larger accuracy"
        )
    if gap > 2.0 * amp:
        where = (
            " (one t* after the snap: the violent post-snap motion, whose ripple of higher "
            "bending modes a ramped start does not remove; the window 'snap' ends before it)"
            if detail["window"] == "through-snap"
            else ""
        )
        return (
            f"{head}: the runs at dt and dt/2 differ by {gap:.2g} rad near the maximum, more "
            f"than twice the ripple on theta there ({amp:.2g} rad), and the difference is taken "
            f"to stay: the motion around the maximum is not resolved at these steps{where}. "
            "Use a smaller dt or a larger accuracy"
        )
    per = part["period"]
    per_txt = "" if per is None else f", period about {per:.2g} t*"
    return (
        f"{head}: theta carries a ripple of {amp:.2g} rad near its maximum (the arch's higher "
        f"bending modes{per_txt}, excited by a sudden start or a pulse and, after the snap, by "
        "the snap itself) whose phase these steps do not resolve: the two runs differ by "
        f"{gap:.2g} rad there, so the maximum can sit on another crest of the ripple. Use a "
        "ramped start (t_ramp > 0; it removes the start's ripple, not the snap's), a smaller "
        "dt, or a larger accuracy"
    )
