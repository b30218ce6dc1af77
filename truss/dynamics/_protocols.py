"""Definitions of the unloading experiments: protocols, precursor data, windows, snap instant.

This module is the single written-down definition of *what* an unloading experiment is; the
reference integrator (:mod:`truss.dynamics._reference`) and the compiled fast path
(:mod:`truss.dynamics._fast`, mirrored in C++) both implement exactly these formulas.

Units and conventions
---------------------
* **Time.** Everything here is in *natural time* ``t̂ = α √(k/m) t`` (``t`` physical time), the
  time of the generated equations of motion. The paper's time is ``t̃ = t̂ / t_osc`` with
  ``t_osc ≈ 9.477`` (the small-oscillation period of the symmetric mode of the *natural* state at
  ``μ = 1/4``, in natural time units; see :mod:`truss.statics`). Conversions are done by the
  public API (:func:`truss.dynamics.simulate`), never here.
* **Rate.** ``r > 0`` is the magnitude of the unloading rate *per natural time*,
  ``r = |dμ/dt̂|``. A rate per ``t_osc`` (the paper's ``|μ̇|``) is ``R = r t_osc``.
* **End-shortening** ``μ`` is dimensionless (end-shortening / (α² × reference length), see
  :mod:`truss.symbolic`). Unloading means ``μ`` *decreases*.
* **Angles.** ``ψ_S``, ``ψ_A`` are the symmetric/antisymmetric angles divided by ``α``; the
  inverted state has ``ψ_S < 0`` and the natural state ``ψ_S > 0`` (the reduced energy has the
  term ``-a1 ψ_S`` with ``a1 > 0``). The sign of ``ψ_A`` is the one of the generated equations.
  Phases are in radians.

Protocols (the value of ``protocol``)
-------------------------------------
``"rest"``
    Sudden start from rest: at ``t̂ = 0`` the state is the static equilibrium of the model at
    ``μ0`` (with the imperfection ``δα̂``), all velocities zero, plus the precursor perturbation;
    ``μ(t̂) = μ0 - r t̂``. Because the load starts moving at full rate while the truss is at
    rest, a start-up oscillation of relative size ``O(r)`` is excited.
``"slow-manifold"``
    As ``"rest"`` but the velocities are those of the slow manifold to first order in ``r``:
    ``dψ/dt̂ (0) = -r dψ_eq/dμ (μ0)``, so that the start-up oscillation is ``O(r²)``;
    ``μ(t̂) = μ0 - r t̂``.
``"adiabatic"``
    The state at ``μ0`` of an unloading at the constant rate ``r`` that began infinitely
    slowly long ago: the second-order slow manifold far up the branch, integrated down to
    ``μ0`` (:mod:`truss.dynamics._adiabatic`); ``μ(t̂) = μ0 - r t̂``. No start-up oscillation to
    the stated ``free_oscillation`` (< 1e-12 by default), so results do not depend on ``μ0``
    except through the window's start. The protocol-free reference: ``"rest"`` and
    ``"slow-manifold"`` leave an ``O(r)`` and ``O(r²)`` start-up oscillation whose phase moves the
    results with ``μ0``.
``"ramp"``
    Start from rest at the equilibrium (plus precursor) and ramp the rate up smoothly over the
    natural time ``T = t_ramp``: ``dμ/dt̂ = -r s(t̂/T)`` with ``s(u) = u²(3 - 2u)`` for
    ``0 <= u <= 1`` and ``s = 1`` for ``u > 1``; hence
    ``μ(t̂) = μ0 - r T (u³ - u⁴/2)`` for ``u <= 1`` and ``μ(t̂) = μ0 - r (t̂ - T/2)`` after.
    (The ramp shape is C¹ and its integral is C².)

Precursor oscillation
---------------------
With amplitude ``ψ_A⁰ >= 0`` (``γ = ψ_A⁰/δα̂``) and phase ``φ`` (radians), the antisymmetric
initial data are shifted from the protocol's values by::

    ψ_A(0)  = ψ_A,eq(μ0)  + ψ_A⁰ cos φ
    ψ̇_A(0) = ψ̇_A,eq(μ0) - ψ_A⁰ ω_A sin φ

where ``ω_A`` is the local antisymmetric small-oscillation angular frequency (per natural time)
of the model's equilibrium at ``μ0``, and ``ψ̇_A,eq`` is 0 (``"rest"``, ``"ramp"``) or the
slow-manifold velocity (``"slow-manifold"``). So ``φ = 0`` starts at the maximum displacement and
``φ = π/2`` at the zero crossing moving in the negative direction; the free oscillation would be
``ψ_A⁰ cos(ω_A t̂ + φ)``.

Snap instant and windows
------------------------
``t_snap``
    The first *upward* zero crossing of ``ψ_S`` (``ψ_S(t̂) = 0`` with ``dψ_S/dt̂ > 0``), located
    by the integrator's event root finding; ``μ_snap = μ(t_snap)``. An experiment that has not
    snapped by :func:`t_stop` is an error.

Every window starts at ``t̂ = 0``; the named windows end at an instant of the trajectory:

``"first-stroke"`` (the default, see *Choice of the default window* below)
    ``[0, t_stroke]``, ``t_stroke`` the first maximum of ``ψ_S`` after the snap: the first root
    of ``dψ_S/dt̂ = 0`` after ``t_snap`` (``dψ_S/dt̂`` going from + to -, so ``ψ_S > 0``
    there), i.e. the end of the snap stroke, where ``ψ_S`` first comes momentarily to rest on
    the natural side. This is the rod's ``"snap"`` window (up to the first maximum of the
    midpoint height after its zero crossing), so the truss and the rod measure the same thing.
    If no such root comes within ``T_STOP_EXTRA`` natural time units after the snap, the
    experiment is an error.
``"unstable-region"``
    ``[0, t_u]``, ``t_u`` the instant with ``μ(t_u) = b1/b2``. From then on
    ``b1 - b2 μ > 0``, so ``f = b1 - b2 μ + b3 ψ_S² > 0`` for *every* ``ψ_S``: ψ_A can no longer
    grow exponentially (it oscillates, forced by ``a0 δα̂``), whatever the symmetric motion
    does. For slow unloading the snap comes first (``μ_snap > b1/b2``) and the window holds the
    snap and the first part of the natural-state oscillation after it. For faster unloading
    (above about 0.094 per ``t_osc`` with ``"slow-manifold"`` from ``μ0 = 0.35``, 0.12 with
    ``"rest"``, for the paper's β and L0C) the lag carries the inverted trajectory below
    ``μ = b1/b2`` before it snaps: the window still ends at ``μ = b1/b2``, *before* the snap
    (the whole exponential-growth phase is inside it), and ``t_snap`` is still located and
    reported, the integration running on to the snap (the snap is required as for every named
    window).
``"to-zero"``
    ``[0, t_0]``, ``t_0`` the instant with ``μ(t_0) = 0`` (the clamps at their natural
    distance). ``0 < b1/b2 < μ_c``, so this window contains ``"unstable-region"``; a snap after
    ``t_0`` is handled as there (the window ends at ``μ = 0``, the snap is still located).
``"to-snap"``
    The window ``[0, t_snap]``.
``"through-snap"``
    The window ``[0, t_snap + t_osc]``: the snap and one small-oscillation period ``t_osc`` of the
    natural state after it (``t_osc`` in natural time units, default 9.477: the period of the
    symmetric mode of the natural state at ``μ = 1/4``).

The ends of ``"unstable-region"`` and ``"to-zero"`` are roots of ``μ(t̂) - μ_end`` (``μ_end``
of :func:`window_mu_level`), the end of ``"first-stroke"`` a root of ``dψ_S/dt̂`` on the
integrator's dense output, each located like ``t_snap`` (SciPy events in the reference path,
Brent's method on the 7th-order interpolant in the compiled one).

``max|ψ_A|`` over a window is the largest of ``|ψ_A|`` at the window's end points and at the
interior roots of ``dψ_A/dt̂ = 0`` (located on the dense output), never the largest step value.
A maximum *on the window's end* (:func:`at_window_end`: ``t_max`` equal to the end to within
the root tolerance :func:`window_end_tolerance`) means that ``|ψ_A|`` was still growing when the
window closed: the value then measures the window's length, not the physics, and every result
says so (``at_window_end``).

Choice of the default window
----------------------------
``DEFAULT_WINDOW = "first-stroke"``: the reported ``max|ψ_A|`` (and ``𝒜``, ``G``) should be a
property of the snap, not of the window's length. Measured on the linear model, protocol
``"slow-manifold"``, ``δα̂ = ψ_A⁰ = 1e-3``, 25 log-spaced rates 0.01 … 3 per ``t_osc`` × 16 phases
(400 experiments), the maximum lies on the window's end in

* 0 experiments for ``"first-stroke"``: at the end of the stroke ``ψ_S`` is largest, so
  ``f = b1 - b2 μ + b3 ψ_S²`` is near its largest and ``ψ_A`` oscillates rather than grows;
* 58 for ``"through-snap"`` (rates 0.03 … 0.11 per ``t_osc``): ``|ψ_A|`` still grows one
  ``t_osc`` after the snap, in the undamped ringing of the natural state, and the reported
  ``𝒜 = G`` is the window's length (10.3 against 8.6 for the stroke at 0.05, 2.18 against 1.79
  at 0.1, both on the window's end);
* 168 for ``"to-snap"`` (the growth goes on through the snap itself);
* 142 for ``"unstable-region"`` (fast unloading: its end, before the snap, cuts the precursor
  oscillation);
* 19 for ``"to-zero"`` (fast unloading); at slow rates it also takes in the ringing after the
  stroke (16.5 at 0.05 per ``t_osc``, the maximum after ``μ`` passed ``b1/b2``, so without
  exponential growth).

``"first-stroke"`` is also the rod's ``"snap"`` window (first maximum of the midpoint height
after its zero crossing), so the truss and the rod report the same quantity. At phase 0 and
rates 0.2 … 1.5 per ``t_osc`` all five windows give the same maximum (the precursor's first
peak near ``t̂ = 0``): the choice matters for slow unloading, where the windows disagree.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "PROTOCOLS",
    "WINDOWS",
    "DEFAULT_WINDOW",
    "MU_STOP",
    "T_STOP_EXTRA",
    "t_stop",
    "ramp_shape",
    "ramp_shape_integral",
    "mu_of_t",
    "mudot_of_t",
    "precursor_offsets",
    "window_end",
    "window_mu_level",
    "window_end_tolerance",
    "at_window_end",
]

#: The start protocols, see the module docstring.
PROTOCOLS: tuple[str, ...] = ("rest", "slow-manifold", "adiabatic", "ramp")

#: The named windows for ``max|ψ_A|``, see the module docstring.
WINDOWS: tuple[str, ...] = ("first-stroke", "unstable-region", "to-zero", "to-snap", "through-snap")

#: The default window (see *Choice of the default window* in the module docstring).
DEFAULT_WINDOW: str = "first-stroke"

#: An integration that has not snapped by :func:`t_stop` is an error (no silent result): the
#: inverted state does not exist for ``μ < μ*`` so a snap must have occurred. ``t_stop`` is the
#: time at which ``μ`` reaches ``MU_STOP`` plus ``T_STOP_EXTRA`` natural time units (≈ 21
#: t_osc), so that fast unloading (which lags behind, ``μ`` dropping by several units within a
#: symmetric period) still has time to snap.
MU_STOP: float = -1.0
T_STOP_EXTRA: float = 200.0


def ramp_shape(u):
    """Ramp shape ``s(u) = u²(3 - 2u)`` on ``[0, 1]``, 0 before, 1 after (dimensionless)."""
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def ramp_shape_integral(u):
    """``S(u) = ∫₀ᵘ s(v) dv = u³ - u⁴/2`` for ``0 <= u <= 1``; ``S(u) = u - 1/2`` for ``u > 1``."""
    u = np.maximum(np.asarray(u, dtype=float), 0.0)
    uc = np.minimum(u, 1.0)
    return np.where(u <= 1.0, uc**3 - 0.5 * uc**4, u - 0.5)


def mu_of_t(t, mu0: float, rate: float, protocol: str, t_ramp: float = 0.0):
    """End-shortening ``μ(t̂)`` of a protocol.

    Parameters
    ----------
    t : float or array_like
        Natural time ``t̂ >= 0``.
    mu0 : float
        ``μ`` at ``t̂ = 0`` (dimensionless).
    rate : float
        Unloading rate magnitude ``r`` per natural time (``r > 0``).
    protocol : {"rest", "slow-manifold", "adiabatic", "ramp"}
    t_ramp : float
        Ramp duration ``T`` in natural time (only used by ``"ramp"``; must be > 0 there).

    Returns
    -------
    float or ndarray
    """
    t = np.asarray(t, dtype=float)
    if protocol == "ramp":
        out = mu0 - rate * t_ramp * ramp_shape_integral(t / t_ramp)
    else:
        out = mu0 - rate * t
    return out if out.ndim else float(out)


def mudot_of_t(t, mu0: float, rate: float, protocol: str, t_ramp: float = 0.0):
    """``dμ/dt̂`` of a protocol (per natural time; negative while unloading).

    Same parameters as :func:`mu_of_t`.
    """
    t = np.asarray(t, dtype=float)
    if protocol == "ramp":
        out = -rate * ramp_shape(t / t_ramp)
    else:
        out = np.full_like(t, -rate)
    return out if out.ndim else float(out)


def precursor_offsets(psi_a0, phase, omega_a):
    """Shifts ``(Δψ_A(0), Δψ̇_A(0))`` of the precursor oscillation.

    Parameters
    ----------
    psi_a0 : float or array_like
        Amplitude ``ψ_A⁰`` (dimensionless, angle / α).
    phase : float or array_like
        Phase ``φ`` in radians.
    omega_a : float or array_like
        Antisymmetric angular frequency at ``μ0``, per natural time.

    Returns
    -------
    tuple of float or ndarray
        ``(ψ_A⁰ cos φ, -ψ_A⁰ ω_A sin φ)``; the second is per natural time.
    """
    psi_a0 = np.asarray(psi_a0, dtype=float)
    phase = np.asarray(phase, dtype=float)
    return psi_a0 * np.cos(phase), -psi_a0 * np.asarray(omega_a, dtype=float) * np.sin(phase)


def t_stop(mu0, rate, protocol: str, t_ramp=0.0):
    """Natural time by which an experiment must have snapped (else it is an error).

    ``(μ0 - MU_STOP)/r (+ T/2 for "ramp") + T_STOP_EXTRA``; ``r`` per natural time, ``T`` the
    ramp's duration in natural time. Vectorised: a float for scalars, else an array.
    """
    t = (mu0 - MU_STOP) / rate + T_STOP_EXTRA
    if protocol == "ramp":
        t = t + 0.5 * t_ramp
    return float(t) if np.ndim(t) == 0 else t


def window_end(window: str, t_snap: float, t_osc: float) -> float:
    """End of a window defined by the snap, in natural time (windows start at ``t̂ = 0``).

    The ends of ``"first-stroke"``, ``"unstable-region"`` and ``"to-zero"`` are instants of the
    trajectory located by the integrators (a ValueError here).

    Parameters
    ----------
    window : {"to-snap", "through-snap"}
    t_snap : float
        Snap instant (natural time).
    t_osc : float
        Natural-state oscillation period (natural time units, default 9.477).
    """
    if window == "to-snap":
        return float(t_snap)
    if window == "through-snap":
        return float(t_snap + t_osc)
    if window in WINDOWS:
        raise ValueError(
            f"the end of the {window!r} window is an instant of the trajectory, located by the "
            "integrator (not a function of t_snap)"
        )
    raise ValueError(f"window must be one of {WINDOWS} (got {window!r})")


def window_mu_level(window: str, b1: float, b2: float) -> float | None:
    """``μ_end`` of a window that ends where ``μ(t̂) = μ_end``, else None.

    ``"unstable-region"``: ``b1/b2`` (the coefficients of ``f = b1 - b2 μ + b3 ψ_S²``);
    ``"to-zero"``: 0.
    """
    if window == "unstable-region":
        return float(b1) / float(b2)
    if window == "to-zero":
        return 0.0
    return None


_EPS = float(np.finfo(float).eps)


def window_end_tolerance(t_end):
    """Root tolerance (natural time) at a window's end ``t_end``: ``1e-15 max(1, |t|) + 4 ε |t|``
    (the reference path's Brent tolerances; the compiled path's are tighter)."""
    if isinstance(t_end, float):
        t = abs(t_end)
        return 1e-15 * max(1.0, t) + 4.0 * _EPS * t
    t = np.abs(np.asarray(t_end, dtype=float))
    out = 1e-15 * np.maximum(1.0, t) + 4.0 * _EPS * t
    return out if out.ndim else float(out)


def at_window_end(t_max, t_end):
    """Whether a maximum at ``t_max`` lies on the window's end ``t_end`` (both in natural
    time), to within :func:`window_end_tolerance`; vectorised."""
    if isinstance(t_max, float) and isinstance(t_end, float):
        return abs(t_max - t_end) <= window_end_tolerance(t_end)  # NaN end: False
    t_max = np.asarray(t_max, dtype=float)
    t_end = np.asarray(t_end, dtype=float)
    out = np.abs(t_max - t_end) <= window_end_tolerance(t_end)
    return out if out.ndim else bool(out)
