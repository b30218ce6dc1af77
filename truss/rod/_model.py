"""Dataclasses of the rod API: the arch, the unloading protocol and the result.

Units and conventions
---------------------
The compiled core works in nondimensional units ``L = 1``, ``B = 1``, ``ρA = 1``: lengths in
``L``, time in ``L² √(ρA/B)``, forces per unit length in ``B/L³``. The Python API states every
time **in units of t*** (``t* = t_star · L² √(ρA/B)``, ``t_star = 0.108`` by default, the
paper's value; the closed form of the lowest period of the natural state at ``μ = 1/4`` is
0.10865, see :func:`truss.rod.shallow_natural_period`), rates ``|μ̇|`` per t*, and the body force
``F`` in units of ``B/L³``. Angles are in radians.

Sign convention: the rod's tangent angle is ``+α(1 + δα̂/2)`` at the left clamp and
``−α(1 − δα̂/2)`` at the right clamp (counter-clockwise from +x), so the clamps point upward, the
natural state bulges up (midpoint height ``h > 0``) and the inverted state has ``h < 0``; this is
the paper's V/W sketch reflected in ``y → −y`` and matches the truss, whose masses lie above the
clamps in the natural state. ``θ`` is the tangent angle at the arclength midpoint
(counter-clockwise from +x): ``θ > 0`` when the arch rises to the right through its middle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..constants import T_STAR as _T_STAR
from ..validation import (
    RATE_RANGE_T_OSC,
    T_RAMP_MAX_UNLOADINGS,
    ParameterError,
    as_choice,
    as_finite,
    as_in_range,
    as_int_in_range,
    as_nonnegative,
    as_positive,
)
from ._shallow import shallow_fold

__all__ = [
    "ArchSpec",
    "Protocol",
    "RodResult",
    "LOADINGS",
    "SCHEMES",
    "ROD_WINDOWS",
    "T_STAR",
    "DT_MIN",
]

#: The paper's t* in units of L²√(ρA/B) (:data:`truss.constants.T_STAR`).
T_STAR = _T_STAR
LOADINGS = ("symmetric", "one-end")
SCHEMES = ("newmark", "implicit-euler")
ROD_WINDOWS = ("to-snap", "snap", "through-snap")
#: Smallest time step (t* units). Newmark's acceleration a = 4 (q − q_pred)/Δt² carries a
#: round-off of ~4 ε_mach |q| / Δt², which grows past the truncation error below ~1e-6 t*
#: (measured on 21 nodes: θ after 0.02 t* agrees with Δt = 1e-6 to 1e-10 rad at Δt = 1e-5 but
#: moves by 5e-8 rad at Δt = 1e-7); far below it the Newton matrix overflows (Δt = 1e-320).
DT_MIN = 1e-6


@dataclass(frozen=True)
class ArchSpec:
    """The clamped elastic strip.

    Parameters
    ----------
    length, bending_stiffness, mass_per_length : float
        ``L``, ``B`` and ``ρA`` (> 0, any consistent units); they only set the time and length
        scales (the solver runs with ``L = B = ρA = 1``).
    alpha : float
        Mean clamp angle α (rad), in (0, π/2).
    dalpha : float
        Relative imperfection δα̂ = δα/α: the clamps are at α(1 + δα̂/2) (left) and
        α(1 − δα̂/2) (right); both must lie in (0, π/2).
    extensibility : float
        ``B / (EA L²)`` (> 0; = (H/L)²/12 for a strip of thickness H); the inextensible limit is
        extensibility → 0 (checked by convergence in the tests).
    n_nodes : int
        Odd number of nodes ≥ 5 (the middle node is the arclength midpoint).
    """

    length: float = 1.0
    bending_stiffness: float = 1.0
    mass_per_length: float = 1.0
    alpha: float = 0.1
    dalpha: float = 0.0
    extensibility: float = 1e-7
    n_nodes: int = 101

    def __post_init__(self):
        s = object.__setattr__
        s(self, "length", as_positive("length", self.length))
        s(self, "bending_stiffness", as_positive("bending_stiffness", self.bending_stiffness))
        s(self, "mass_per_length", as_positive("mass_per_length", self.mass_per_length))
        s(
            self,
            "alpha",
            as_in_range("alpha", self.alpha, 0.0, math.pi / 2, lo_open=True, hi_open=True),
        )
        s(self, "dalpha", as_finite("dalpha", self.dalpha))
        for side, ang in (
            ("left", self.alpha * (1 + self.dalpha / 2)),
            ("right", self.alpha * (1 - self.dalpha / 2)),
        ):
            if not 0.0 < ang < math.pi / 2:
                raise ParameterError(
                    f"{side} clamp angle alpha*(1 {'+' if side == 'left' else '-'} dalpha/2) "
                    f"must be in (0, pi/2) rad (got {ang!r} from alpha={self.alpha!r}, "
                    f"dalpha={self.dalpha!r})"
                )
        s(
            self,
            "extensibility",
            as_in_range("extensibility", self.extensibility, 0.0, 1e-2, lo_open=True),
        )
        n = as_int_in_range("n_nodes", self.n_nodes, 5, 100001)
        if n % 2 == 0:
            raise ParameterError(
                f"n_nodes must be an odd integer in [5, 100001] (got {self.n_nodes!r})"
            )
        s(self, "n_nodes", n)

    @property
    def time_scale(self) -> float:
        """``L² √(ρA/B)``: the solver's unit of time in physical units."""
        return self.length**2 * math.sqrt(self.mass_per_length / self.bending_stiffness)

    @property
    def delta_alpha(self) -> float:
        """δα = α δα̂ (rad)."""
        return self.alpha * self.dalpha


@dataclass(frozen=True)
class Protocol:
    """An unloading experiment. Every time is in units of t*; rates are per t*.

    Parameters
    ----------
    mu0 : float
        Initial end-shortening μ0 = ΔL/(α²L) of the inverted state (must exceed the fold, ≈ 0.247;
        the stable inverted state needs μ0 > μ_c ≈ 1/4).
    rate : float
        Unloading rate |μ̇| per t*, in [1e-5, 1e3] (the truss's range per t_osc): μ(t) = μ0 −
        rate·t for t ≥ t_hold.
    loading : {"symmetric", "one-end"}
        Both ends moving at half speed (the paper's simulations), or the right end only (the
        experiments' linear motor; its sudden start excites precursor oscillations).
    t_ramp : float
        0: sudden start of the end speed; > 0: the speed ramps up as s(u) = u²(3 − 2u),
        u = t/t_ramp (the truss "ramp" protocol). At most 10 unloading times mu0/rate.
    t_hold : float
        Ends held at μ0 for 0 ≤ t < t_hold before unloading (0 by default).
    force : float
        Horizontal body force per unit length F (+x), in units of B / L³, applied for
        force_start < t ≤ force_start + force_duration (the paper's "push to the left or
        right"; a uniform vertical force cannot excite the antisymmetric mode).
    force_start, force_duration : float
        The pulse (t* units).
    damping : float
        Viscous damping rate c (per t*): force −c ρA v per unit length.
    scheme : {"newmark", "implicit-euler"}
        Newmark-β with β = 1/4, γ = 1/2 (energy-conserving) or implicit Euler (dissipative).
    dt : float
        Nominal time step (t* units), in [1e-6, 1] (:data:`DT_MIN`); halved on Newton failure
        and grown back.
    window : {"to-snap", "snap", "through-snap"}
        Window of θ_max: [t_p, t_snap], [t_p, t_h] or [t_p, t_snap + t_after], t_p the end of
        the force pulse (0 without one: the forced push is excluded); t_snap is the first
        upward zero crossing of the midpoint height h, t_h the first maximum of h after it (the
        end of the snap motion; the rod's natural state has a 2:1 internal resonance that pumps
        the asymmetry after the snap, which "through-snap" includes).
    t_after : float
        Length of the window after the snap (t* units; 1 = one natural-state period).
    theta_osc_window : float or None
        θ_osc is half the peak-to-peak of θ over [t_p, t_p + theta_osc_window], t_p the end of
        the pulse (0 without a pulse); None: the period of the lowest antisymmetric mode at μ0.
    t_star : float
        t* in units of L²√(ρA/B) (0.108, the paper's value).
    shape_times : tuple of float
        Instants (t* units) at which the shape is returned.
    t_max : float or None
        Hard end of the run (t* units); None: long enough to pass μ = 0.15.
    """

    mu0: float = 0.35
    rate: float = 0.1
    loading: str = "symmetric"
    t_ramp: float = 0.0
    t_hold: float = 0.0
    force: float = 0.0
    force_start: float = 0.0
    force_duration: float = 0.05
    damping: float = 0.0
    scheme: str = "newmark"
    dt: float = 0.005
    window: str = "through-snap"
    t_after: float = 1.0
    theta_osc_window: float | None = None
    t_star: float = T_STAR
    shape_times: tuple = field(default_factory=tuple)
    t_max: float | None = None

    def __post_init__(self):
        s = object.__setattr__
        # no inverted equilibrium of the shallow inextensible arch exists below its fold
        mu0 = as_in_range("mu0", self.mu0, shallow_fold()[1], 10.0, lo_open=True)
        s(self, "mu0", mu0)
        rate = as_positive("rate", self.rate)
        s(self, "rate", as_in_range("rate (per t*)", rate, *RATE_RANGE_T_OSC))
        s(self, "loading", as_choice("loading", self.loading, LOADINGS))
        # a ramp longer than a few unloading times mu0/rate is not an unloading (a hold, used
        # for free oscillations with t_max, is not bounded)
        t_max = T_RAMP_MAX_UNLOADINGS * mu0 / self.rate
        t_ramp = as_nonnegative("t_ramp", self.t_ramp)
        if t_ramp > t_max:
            raise ParameterError(
                f"t_ramp (t* units) must be <= {t_max:.6g}, {T_RAMP_MAX_UNLOADINGS:g} times "
                f"the unloading time mu0/rate (got {self.t_ramp!r})"
            )
        s(self, "t_ramp", t_ramp)
        s(self, "t_hold", as_nonnegative("t_hold", self.t_hold))
        s(self, "force", as_finite("force", self.force))
        s(self, "force_start", as_nonnegative("force_start", self.force_start))
        s(self, "force_duration", as_nonnegative("force_duration", self.force_duration))
        s(self, "damping", as_nonnegative("damping", self.damping))
        s(self, "scheme", as_choice("scheme", self.scheme, SCHEMES))
        s(self, "dt", as_in_range("dt (t* units)", self.dt, DT_MIN, 1.0))
        s(self, "window", as_choice("window", self.window, ROD_WINDOWS))
        s(self, "t_after", as_nonnegative("t_after", self.t_after))
        if self.theta_osc_window is not None:
            s(self, "theta_osc_window", as_positive("theta_osc_window", self.theta_osc_window))
        s(self, "t_star", as_positive("t_star", self.t_star))
        st = tuple(as_nonnegative(f"shape_times[{i}]", x) for i, x in enumerate(self.shape_times))
        s(self, "shape_times", st)
        if self.t_max is not None:
            s(self, "t_max", as_positive("t_max", self.t_max))

    @property
    def pulse_end(self) -> float:
        """End of the force pulse (t* units; 0 without a pulse)."""
        if self.force == 0.0 or self.force_duration == 0.0:
            return 0.0
        return self.force_start + self.force_duration


@dataclass(frozen=True)
class RodResult:
    """Outcome of one arch experiment. Times in units of t*, angles in rad, heights in L.

    Attributes
    ----------
    t, mu, theta, h : ndarray
        Time, end-shortening μ(t), midpoint angle θ(t) and midpoint height h(t).
    e_kin, e_bend, e_stretch, work : ndarray
        Kinetic, bending and stretching energies and the work of the body force, in units of
        B/L (the boundary work of the moving ends is not included).
    shapes : ndarray
        Node positions at ``shape_t``, shape ``(len(shape_t), n_nodes, 2)``, in units of L.
    shape_t : ndarray
    q0 : ndarray
        The initial equilibrium (n_nodes, 2).
    static_residual : float
        |∇E|_∞ of the initial equilibrium (B/L²).
    theta0, h0 : float
        θ and h of the initial equilibrium.
    t_snap, mu_snap : float or None
        First upward zero crossing of h and μ there (None if it did not snap).
    theta_max, t_theta_max : float
        max |θ| over the window and its instant (parabolic refinement of the sampled maximum).
    theta_max_signed : float
        θ at that instant.
    theta_osc : float
        Precursor amplitude: half the peak-to-peak of θ over the θ_osc window.
    amplification : float or None
        𝒜 = θ_max / θ_osc; None where it is not defined: without a precursor pulse (θ_osc then
        measures the slow drift of θ under the imperfection and the unloading, not an
        oscillation) or with θ_osc at round-off level (< 1e-12). ``amplification_note`` says
        why.
    growth : float or None
        G = θ_max / δα with δα = α δα̂ (None if δα̂ = 0).
    window : tuple of float
    arch, protocol : ArchSpec, Protocol
    stats : dict
        Steps, rejected steps, Newton iterations, smallest step.
    amplification_note : str
        Empty when 𝒜 is defined, else the reason it is not.
    antisymmetric_period : float or None
        Period (t* units) of the lowest-frequency antisymmetric mode of the inverted state at
        μ0 (:func:`truss.rod.antisymmetric_period`): the length of the θ_osc window unless
        ``protocol.theta_osc_window`` is given. Its mesh error is in ``errors`` (its time error
        is zero: it is a static eigenvalue).
    osc_window : tuple of float or None
        The θ_osc window ``(t_p, min(t_p + window, t_snap))`` actually used (t* units).
    warnings : tuple of str
        Why the result should not be trusted as it stands: a mesh below the validated minimum
        (:data:`truss.rod.VALIDATED_MIN_NODES` nodes), a snap past μ = 0. Also issued as
        :class:`truss.rod.RodWarning`.
    errors : dict or None
        Error estimates of the headline values when :func:`truss.rod.run` was asked for them
        (``accuracy=`` or ``mesh_error=True``), absolute, in the units of the values:
        ``time`` and ``mesh`` (per value, or None if that part was not estimated), ``total``
        (per value: the sum of every estimated part; None only where the value itself is
        undefined), ``total_is_lower_bound`` (per value: True where a part is missing, so that
        ``total`` is only a lower bound), ``unknown`` (part, or ``"time:<value>"``, → why it is
        not estimated), ``dt`` (the step used, t*), ``accuracy`` (the requested relative
        accuracy on θ_max), ``met``, ``axial_period``, ``axial_waves_resolved``,
        ``validated_min_nodes`` and ``method``. ``time`` also holds ``ripple_theta`` and
        ``ripple_theta_gap`` (rad): the ripple of θ near θ_max and the largest difference of
        the last two runs there (A and D of :mod:`truss.rod._ripple`), and the same for θ_osc
        (``ripple_theta_osc``, ``ripple_theta_osc_gap``). See :func:`truss.rod.run`.
    """

    t: np.ndarray
    mu: np.ndarray
    theta: np.ndarray
    h: np.ndarray
    e_kin: np.ndarray
    e_bend: np.ndarray
    e_stretch: np.ndarray
    work: np.ndarray
    shapes: np.ndarray
    shape_t: np.ndarray
    q0: np.ndarray
    static_residual: float
    theta0: float
    h0: float
    t_snap: float | None
    mu_snap: float | None
    theta_max: float
    t_theta_max: float
    theta_max_signed: float
    theta_osc: float
    amplification: float | None
    growth: float | None
    window: tuple
    arch: ArchSpec
    protocol: Protocol
    stats: dict
    amplification_note: str = ""
    errors: dict | None = None
    antisymmetric_period: float | None = None
    osc_window: tuple | None = None
    warnings: tuple = ()

    def __repr__(self) -> str:
        a, p = self.arch, self.protocol

        def f(v):
            return "None" if v is None else f"{v:.6g}"

        amp = f(self.amplification) if self.amplification is not None else "undefined"
        err = ""
        if self.errors is not None:
            e = self.errors["total"]["theta_max"]
            low = self.errors["total_is_lower_bound"]["theta_max"]
            err = f" ± {e:.2g} " + (
                "(lower bound: "
                + ", ".join(
                    u
                    for u in sorted(self.errors["unknown"])
                    if u in ("time", "mesh") or u == "time:theta_max"
                )
                + " error not estimated)"
                if low
                else "(time + mesh estimate)"
            )
        lines = [
            f"RodResult(alpha={a.alpha:g} rad, dalpha={a.dalpha:g}, n_nodes={a.n_nodes}, "
            f"rate={p.rate:g} per t*, loading={p.loading!r}, window={p.window!r})",
            f"  theta_max     {f(self.theta_max)} rad{err} at t = {self.t_theta_max:.4g} t*",
            f"  theta_osc     {f(self.theta_osc)} rad",
            f"  amplification {amp}"
            + (f" ({self.amplification_note})" if self.amplification_note else ""),
            f"  growth        {f(self.growth)}",
            f"  mu_snap       {f(self.mu_snap)} at t_snap = {f(self.t_snap)} t*",
            f"  window        [{self.window[0]:.4g}, {self.window[1]:.4g}] t*; "
            f"{len(self.t)} samples, {self.stats['steps']} steps, dt = {p.dt:g} t*",
        ]
        lines += [f"  warning: {w}" for w in self.warnings]
        return "\n".join(lines)

    def summary(self) -> dict:
        """JSON-able summary (keys theta_max, theta_osc, amplification, growth, mu_snap, ...)."""
        return {
            "theta_max": float(self.theta_max),
            "theta_osc": float(self.theta_osc),
            "amplification": None if self.amplification is None else float(self.amplification),
            "amplification_note": self.amplification_note,
            "growth": None if self.growth is None else float(self.growth),
            "mu_snap": None if self.mu_snap is None else float(self.mu_snap),
            "t_snap": None if self.t_snap is None else float(self.t_snap),
            "t_theta_max": float(self.t_theta_max),
            "theta0": float(self.theta0),
            "h0_over_alpha_L": float(self.h0 / self.arch.alpha),
            "static_residual": float(self.static_residual),
            "window": [float(w) for w in self.window],
            "antisymmetric_period": None
            if self.antisymmetric_period is None
            else float(self.antisymmetric_period),
            "osc_window": None if self.osc_window is None else [float(w) for w in self.osc_window],
            "time_unit": "t_star",
            "t_star": float(self.protocol.t_star),
            **{k: (float(v) if isinstance(v, float) else int(v)) for k, v in self.stats.items()},
            "warnings": list(self.warnings),
            **({} if self.errors is None else {"errors": self.errors}),
        }
