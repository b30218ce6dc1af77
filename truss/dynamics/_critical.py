"""The critical unloading rate of the perfect truss and the local constants κ and c.

On the symmetric trajectory (δα̂ = 0, ψ_A ≡ 0) of an unloading experiment, the antisymmetric
stiffness is ``f(t) = f(ψ_S(t); μ(t)) = b1 - b2 μ(t) + b3 ψ_S(t)²`` (the paper's eq. fDefn). The
critical rate ``r_c`` is the rate at which ``min_t f`` over the trajectory up to the snap just
touches zero: for ``r > r_c`` the trajectory lags enough that ``f > 0`` throughout, for
``r < r_c`` ``f`` becomes negative for a while (exponential growth of ψ_A). ``min f`` is located
on the dense output at a root of ``df/dt̂ = -b2 μ̇ + 2 b3 ψ_S ψ̇_S``; ``r_c`` is a root of
``r ↦ min f`` found by Brent's method.

At ``r_c`` the minimum is at ``t*`` with ``f(t*) = f'(t*) = 0`` and
``κ = f''(t*)``, computed analytically along the trajectory:
``d²f/dt̂² = -b2 μ̈ + 2 b3 (ψ̇_S² + ψ_S ψ̈_S)`` with ψ̈_S from the generated right-hand side. In
the paper's time ``t̃ = t̂/t_osc``, ``κ̃ = t_osc² κ̂``, and ``c = a0 t_osc / sqrt(κ̃)``
(paper's eq. CriticalEqn; ``= a0 / sqrt(κ̂)``, so c does not depend on t_osc).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .. import statics
from .._display import block, number, per_time
from ..validation import (
    RATE_RANGE_T_OSC,
    ParameterError,
    as_choice,
    as_in_range,
    as_int_in_range,
)
from ._adiabatic import adiabatic_start
from ._experiment import ERROR_SAFETY, Experiment, as_experiment
from ._fast import available_models, run_fast
from ._protocols import mu_of_t, mudot_of_t
from ._reference import Trajectory, integrate
from ._roots import POINTS_PER_TURN, Scan, polish, scan_min_f

__all__ = ["CRITICAL_DEFAULTS", "SEARCH_RANGE_T_OSC", "CriticalRate", "critical_rate", "min_f"]


@dataclass(frozen=True)
class CriticalRate:
    """The critical rate and the local constants of the critical trajectory.

    What was computed on (truss, ``mu0``, ``protocol``, ``model``, ``t_osc``, ``time_unit``,
    tolerances) is the :attr:`experiment`'s: ``cr.experiment.mu0`` and so on. Rates and times
    are in its ``time_unit`` unless the name says otherwise.

    Attributes
    ----------
    rate : float
        ``|μ̇|_c`` per ``time_unit``.
    rate_natural : float
        ``|dμ/dt̂|_c`` per natural time.
    kappa : float
        ``f''(t*)`` in ``time_unit`` (per t_osc² or per natural time²).
    kappa_natural, kappa_t_osc : float
        ``f''(t*)`` per natural time² and per t_osc².
    c : float
        ``a0 t_osc / sqrt(κ̃)`` (dimensionless; κ̃ in t_osc units).
    t_star : float
        Time of the touching minimum (``time_unit``), from the start of the protocol.
    mu_at_t_star, psi_s_at_t_star : float
        μ and ψ_S at ``t*`` (dimensionless).
    a0 : float
        The coefficient a0 of the reduced energy at the experiment's β, L0C.
    trajectory : Trajectory
        The critical trajectory (dense, natural time).
    min_f_bracket : tuple
        ``min f`` at ``r_c (1 ∓ 1e-6)`` (their signs differ: the root is simple).
    experiment : Experiment
        The perfect experiment (δα̂ = ψ_A⁰ = 0, window ``"to-snap"``) at the critical rate, in
        the requested ``time_unit``, with the tolerances used.
    errors : dict
        Error estimates by name: ``"rate"`` (per ``time_unit``), ``"kappa"`` (in ``kappa``'s
        unit) and ``"c"`` (dimensionless); each the sum of the changes under a hundredfold
        tighter integration tolerance, under the next lower start of the adiabatic protocol
        (its free oscillation), and the root's tolerance and residual. Always all three keys.
    error_budget : dict
        The parts of ``errors["rate"]`` (per ``time_unit``): ``"tolerance"``, ``"root"`` and,
        for the adiabatic protocol, ``"start"``.
    rate_all : tuple of float
        Every zero of ``rate ↦ min f`` found in the searched range (``time_unit``), sorted;
        ``rate`` is the lowest. More than one only with a start-up oscillation.
    growth_intervals : tuple of (float, float)
        Rates (``time_unit``) in the searched range where ``min f < 0`` (ψ_A grows).
    search_range : (float, float)
        The scanned rates (``time_unit``); None with a user bracket.
    scan : Scan or None
        The scan (natural time) of ``min f``; ``scan_step`` its step in the inverse rate
        (``time_unit``; 0 for the log-spaced adiabatic scan).
    free_oscillation : float or None
        The adiabatic start's free-oscillation estimate (``"adiabatic"`` only).
    """

    rate: float
    rate_natural: float
    kappa: float
    kappa_natural: float
    kappa_t_osc: float
    c: float
    t_star: float
    mu_at_t_star: float
    psi_s_at_t_star: float
    a0: float
    trajectory: Trajectory
    min_f_bracket: tuple
    experiment: Experiment
    errors: dict
    error_budget: dict
    rate_all: tuple
    growth_intervals: tuple
    search_range: tuple | None
    scan: Scan | None
    scan_step: float | None
    free_oscillation: float | None

    def __repr__(self) -> str:
        exp, err = self.experiment, self.errors
        unit = exp.time_unit if exp.time_unit == "t_osc" else "natural time"
        roots = len(self.rate_all)
        return block(
            f"CriticalRate ({exp.model} model, {exp.protocol} start, μ0 = {number(exp.mu0)})",
            [
                (
                    "rate",
                    f"|μ̇|_c = {number(self.rate, err['rate'])} "
                    f"{per_time(exp.time_unit)} ({number(self.rate_natural)} per natural time)",
                ),
                (
                    "kappa",
                    f"κ = f''(t*) = {number(self.kappa, err['kappa'])} "
                    f"{per_time(exp.time_unit, 2)}",
                ),
                ("c", f"c = a0 t_osc/√κ_t_osc = {number(self.c, err['c'])}"),
                (
                    "t*",
                    f"{number(self.t_star)} {unit}, μ(t*) = {number(self.mu_at_t_star)}, "
                    f"ψ_S(t*) = {number(self.psi_s_at_t_star)}",
                ),
                None if roots <= 1 else ("all roots", ", ".join(map(number, self.rate_all))),
                ("t_osc", f"{number(exp.t_osc)} natural time units"),
            ],
        )

    def summary(self) -> dict:
        """JSON-able scalars: the values, the experiment's ``t_osc``, ``mu0``, ``protocol``,
        ``time_unit`` and ``model``, and the error estimates (``rate_c_error``,
        ``kappa_error``, ``c_error``, ``error_budget``)."""
        exp = self.experiment
        out = {
            k: getattr(self, k)
            for k in (
                "rate_natural",
                "kappa",
                "kappa_natural",
                "kappa_t_osc",
                "c",
                "t_star",
                "mu_at_t_star",
                "psi_s_at_t_star",
                "a0",
            )
        }
        out.update({k: getattr(exp, k) for k in ("t_osc", "mu0", "protocol", "time_unit")})
        out.update(
            model=exp.model,
            kappa_error=self.errors["kappa"],
            c_error=self.errors["c"],
            error_budget=self.error_budget,
            free_oscillation=self.free_oscillation,
            scan_step=self.scan_step,
        )
        return {
            "rate_c": self.rate,
            "rate_c_error": self.errors["rate"],
            "rate_c_all": list(self.rate_all),
            "growth_intervals": [list(g) for g in self.growth_intervals],
            "search_range": None if self.search_range is None else list(self.search_range),
            "scan_points": None if self.scan is None else int(self.scan.rates.size),
            **out,
        }


def _f_parts(traj: Trajectory, t, coef):
    z = traj.reduced(t)
    e = traj.exp
    mu = mu_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural)
    mud = mudot_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural)
    f = coef["b1"] - coef["b2"] * mu + coef["b3"] * z[0] ** 2
    fd = -coef["b2"] * mud + 2 * coef["b3"] * z[0] * z[2]
    return f, fd, z, mu


def _f_second(traj: Trajectory, t, coef):
    """Analytic d²f/dt̂² at natural time ``t`` (scalar)."""
    e = traj.exp
    mu = float(mu_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural))
    y = traj(t)
    acc = e.module.rhs(t, y, *e.params(mu))
    # μ̈: zero for constant-rate protocols, -r s'(u)/T during a ramp
    mudd = 0.0
    if e.protocol == "ramp" and t < e.t_ramp_natural:
        u = t / e.t_ramp_natural
        mudd = -e.rate_natural * 6 * u * (1 - u) / e.t_ramp_natural
    return float(-coef["b2"] * mudd + 2 * coef["b3"] * (y[2] ** 2 + y[0] * acc[2]))


def min_f(exp: Experiment, y0=None):
    """``(min f, t_min, trajectory)`` over the trajectory of ``exp`` up to the snap.

    ``f = b1 - b2 μ + b3 ψ_S²`` is the antisymmetric stiffness of the paper's eq. (fDefn); the
    minimum is located on the dense output (a root of ``df/dt̂``); ``t_min`` is in natural time.
    The experiment's integrator and tolerances are used; ``y0`` replaces its initial state.
    """
    traj = integrate(exp, y0, stop_at_snap=True)
    coef = exp.coefficients
    t_end = traj.t_snap
    grid = []
    ts = traj.ts[traj.ts <= t_end]
    for a, b in zip(ts[:-1], ts[1:], strict=True):
        grid.extend(np.linspace(a, b, 5)[:-1])
    grid = np.append(np.asarray(grid), t_end)
    f, fd, _, _ = _f_parts(traj, grid, coef)
    i_best = int(np.argmin(f))
    best_f, best_t = float(f[i_best]), float(grid[i_best])
    for i in np.nonzero((fd[:-1] < 0) & (fd[1:] >= 0))[0]:
        tr = brentq(
            lambda t: float(_f_parts(traj, t, coef)[1]),
            grid[i],
            grid[i + 1],
            xtol=1e-14 * max(1.0, grid[i + 1]),
            rtol=4 * np.finfo(float).eps,
            maxiter=200,
        )
        fv = float(_f_parts(traj, tr, coef)[0])
        if fv < best_f:
            best_f, best_t = fv, tr
    return best_f, best_t, traj


#: How :func:`critical_rate` computes (the ``method`` of its engine choices).
CRITICAL_RATE_METHOD = "compiled scan and roots, SciPy DOP853 trajectory at the root"

#: Defaults of :func:`critical_rate` where they differ from :class:`Experiment`'s.
CRITICAL_DEFAULTS = {"protocol": "adiabatic", "rtol": 1e-12, "atol": 1e-14}
#: Safety factor of the tolerance part of the error estimates (see ``_errors``).
SAFETY = ERROR_SAFETY
#: The default search range of the critical rate, per t_osc.
SEARCH_RANGE_T_OSC = (0.01, 1.0)


def critical_rate(
    experiment=None,
    /,
    *,
    bracket=None,
    rate_range=None,
    resolution: int = POINTS_PER_TURN,
    xtol=1e-12,
    **kwargs,
) -> CriticalRate:
    """The critical unloading rate ``|μ̇|_c`` of the perfect truss, κ and c, with errors.

    ``min f`` over the symmetric trajectory up to the snap (:func:`min_f`) is scanned over
    ``rate_range`` on the compiled core, resolving the structure a start-up oscillation puts
    in it (:mod:`truss.dynamics._roots`); every sign change is polished on the reference path.
    ``rate`` is the lowest zero, ``rate_all`` all of them; κ and c are those of the lowest.

    Parameters
    ----------
    experiment : Experiment, optional
        The experiment whose rate is sought: its truss (``model`` "linear" or "quartic", which
        agree on ψ_A ≡ 0; ``beta``, ``l0c``, ``t_osc``), start (``mu0``, ``protocol``,
        ``t_ramp``), ``time_unit`` and tolerances are used; its rate, imperfection, precursor
        and window are not (the critical rate is defined on the perfect, symmetric trajectory
        up to the snap). Default: built from ``kwargs``.
    bracket : (float, float), optional
        Rates (per ``time_unit``) bracketing one critical rate: only it is sought (no scan).
    rate_range : (float, float), optional
        The searched rates (per ``time_unit``); default 0.01 … 1 per t_osc.
    resolution : int
        Scan points per turn of the start-up oscillation's phase (the adiabatic scan has
        ``2 × resolution`` log-spaced points); see :mod:`truss.dynamics._roots`.
    xtol : float
        Absolute tolerance of each root in the rate (per natural time).
    **kwargs
        Fields of :class:`Experiment`; for a keyword call the defaults differ from the
        experiment's: ``protocol="adiabatic"`` (the protocol-free critical rate: no start-up
        oscillation, independent of ``mu0``), ``rtol=1e-12``, ``atol=1e-14``. The other
        protocols give protocol-dependent rates (a sudden start from rest changes r_c by tens
        of percent with ``mu0``; see docs/reproduction/dynamics.rst).

    Returns
    -------
    CriticalRate
    """
    exp = as_experiment(experiment, kwargs, CRITICAL_DEFAULTS)
    as_choice("model", exp.model, ("linear", "quartic"))
    resolution = as_int_in_range("resolution", resolution, 4, 1000)
    as_in_range("rtol", exp.rtol, 0.0, 1e-6, lo_open=True)
    xtol = as_in_range("xtol", xtol, 0.0, 1e-3, lo_open=True)
    perfect = exp.replace(
        rate=None,
        time_unit="natural",
        t_ramp=exp.t_ramp_natural,
        window="to-snap",
        dalpha=0.0,
        psi_a0=0.0,
        phase=0.0,
        method="reference",
        integrator="DOP853",
    )

    m = _min_f_function(perfect)

    scan, search = None, None
    if bracket is not None:
        roots = [_root_in_bracket(m, bracket, exp, xtol)]
    else:
        lo, hi = _search_range(exp, rate_range)
        search = (lo * exp.unit_scale, hi * exp.unit_scale)
        scan = scan_min_f(perfect, lo, hi, points_per_turn=resolution)
        roots = _roots_of_scan(m, scan, xtol, exp)
    return _critical_result(exp, perfect, roots, scan, search, xtol)


def _root_in_bracket(m, bracket, exp: Experiment, xtol: float) -> float:
    """The zero of ``m`` in the user's bracket (per ``time_unit``), in natural time."""
    lo, hi = _user_bracket(bracket, exp)
    mlo, mhi = m(lo), m(hi)
    if np.signbit(mlo) == np.signbit(mhi):
        scale = exp.unit_scale
        raise ParameterError(
            f"bracket does not contain a critical rate: min f = {mlo:.3g} at "
            f"{lo * scale:g} and {mhi:.3g} at {hi * scale:g} per {exp.time_unit} (need "
            "opposite signs)"
        )
    return polish(m, lo, hi, xtol=xtol)


def _min_f_function(perfect: Experiment):
    """``m(r)``: min f of the perfect experiment at rate ``r`` (natural time).

    On the compiled core when it is built (the scan's integrator, DOP853 at the experiment's
    tolerances; about a hundred times cheaper than SciPy), on SciPy's DOP853 otherwise. The
    critical state, κ and the error estimates are then computed on the reference path at the
    root (:func:`_critical_result`), whose ``root`` budget term ``|m(r_c)/m'|`` includes the
    difference between the two integrators' min f at the root.
    """
    try:
        available = perfect.model in available_models()
    except ImportError:
        available = False
    if not available:
        return lambda r: min_f(perfect.replace(rate=r))[0]
    fast = perfect.replace(method="fast")
    return lambda r: float(run_fast(fast.replace(rate=r))["f_min"])


def _kappa_at_minimum(exp: Experiment, t: float, psi_s: float) -> float:
    """κ̂ = f''(t) at an interior minimum of f of the perfect experiment (ψ_A ≡ 0), from
    ``t`` and ψ_S(t) alone: f' = 0 there gives dψ_S/dt̂ = b2 μ̇ / (2 b3 ψ_S), and the model's
    right-hand side gives d²ψ_S/dt̂²."""
    coef = exp.coefficients
    args = (exp.mu0, exp.rate_natural, exp.protocol, exp.t_ramp_natural)
    mu, mud = float(mu_of_t(t, *args)), float(mudot_of_t(t, *args))
    dpsi = coef["b2"] * mud / (2 * coef["b3"] * psi_s)
    acc = exp.module.rhs(t, np.array([psi_s, 0.0, dpsi, 0.0]), *exp.params(mu))
    mudd = 0.0
    if exp.protocol == "ramp" and t < exp.t_ramp_natural:
        u = t / exp.t_ramp_natural
        mudd = -exp.rate_natural * 6 * u * (1 - u) / exp.t_ramp_natural
    return float(-coef["b2"] * mudd + 2 * coef["b3"] * (dpsi**2 + psi_s * acc[2]))


def _fast_probe(perfect: Experiment):
    """``probe(r, tight=False, y0=None) -> (min f, κ̂)`` at rate ``r`` (natural time) for the
    error estimates: on the compiled core when built (κ̂ from :func:`_kappa_at_minimum`), on
    the reference path otherwise. ``tight`` uses :meth:`Experiment.tightened`; ``y0`` replaces
    the start state."""
    try:
        available = perfect.model in available_models()
    except ImportError:
        available = False

    def probe(r, tight=False, y0=None):
        exp = perfect.replace(rate=r)
        if tight:
            exp = exp.tightened()
        if not available:
            fmin, kap, _, _ = _kappa(exp, r, y0)
            return fmin, kap
        out = run_fast(exp, y0=y0)
        t, psi = float(out["t_fmin"]), float(out["psi_s_at_fmin"])
        return float(out["f_min"]), _kappa_at_minimum(exp, t, psi)

    return probe


def _rate_pair(name: str, pair, exp: Experiment):
    """A pair of rates ``lo < hi`` (per ``time_unit``) inside the rate range of the experiment
    (:data:`truss.validation.RATE_RANGE_T_OSC`), in natural time."""
    try:
        a, b = pair
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a pair of rates (lo, hi) (got {pair!r})") from None
    unit = exp.time_unit
    r_lo, r_hi = (r * exp.unit_scale / exp.t_osc for r in RATE_RANGE_T_OSC)
    lo = as_in_range(f"{name}[0] (per {unit})", a, r_lo, r_hi)
    hi = as_in_range(f"{name}[1] (per {unit})", b, r_lo, r_hi)
    if not lo < hi:
        raise ParameterError(f"{name} must be sorted, lo < hi (got {pair!r})")
    return lo / exp.unit_scale, hi / exp.unit_scale


def _user_bracket(bracket, exp: Experiment):
    """The user's bracket in natural-time rates (lo < hi, both in the rate range)."""
    return _rate_pair("bracket", bracket, exp)


def _search_range(exp: Experiment, rate_range):
    """The searched rates in natural time: the user's range or 0.01 … 1 per t_osc."""
    if rate_range is None:
        return tuple(r / exp.t_osc for r in SEARCH_RANGE_T_OSC)
    return _rate_pair("rate_range", rate_range, exp)


def _roots_of_scan(m, scan: Scan, xtol: float, exp: Experiment | None = None) -> list[float]:
    brackets = scan.brackets()
    if not brackets:
        lo, hi = scan.rates[0], scan.rates[-1]
        scale, unit = (1.0, "natural time") if exp is None else (exp.unit_scale, exp.time_unit)
        hint = "pass rate_range"
        if exp is not None and np.all(scan.min_f < 0):
            mu_loss, loss = statics.loss_of_inverted_state(exp.coefficients)
            what = "mu_c" if loss == "pitchfork" else "mu*"
            hint = (
                f"mu0 = {exp.mu0:g} starts too close to {what} = {mu_loss:.6g} for this search "
                "range (f < 0 is reached at every rate); raise mu0 or pass a rate_range of "
                "faster rates"
            )
        raise ParameterError(
            f"min f does not change sign between the rates {lo * scale:.6g} and "
            f"{hi * scale:.6g} per {unit} (min f = {scan.min_f[0]:.3g} … "
            f"{scan.min_f[-1]:.3g}); {hint}"
        )
    widen = 0.5 * float(np.min(np.diff(scan.rates)))
    return sorted(polish(m, a, b, xtol=xtol, widen=widen) for a, b in brackets)


def _growth_intervals(roots, scan: Scan | None, scale: float) -> tuple:
    """Intervals of the scanned range where min f < 0, from the polished roots."""
    if scan is None:
        return ()
    edges = [float(scan.rates[0]), *roots, float(scan.rates[-1])]
    negative = bool(scan.min_f[0] < 0)
    out = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        if negative:
            out.append((a * scale, b * scale))
        negative = not negative
    return tuple(out)


def _kappa(exp: Experiment, rate: float, y0=None):
    """``(min f, κ̂, t*, trajectory)`` at ``rate``: κ̂ = f'' (per natural time²) at the minimum
    of f, from the one trajectory."""
    fmin, t_star, traj = min_f(exp.replace(rate=rate), y0)
    return fmin, _f_second(traj, t_star, exp.coefficients), t_star, traj


def _critical_result(exp, perfect, roots, scan, search, xtol) -> CriticalRate:
    """κ, c, the state at t* and the error estimates at the lowest root (natural time inside)."""
    scale = exp.unit_scale
    rc = roots[0]
    m0, kappa_nat, t_star, traj = _kappa(perfect, rc)
    if not kappa_nat > 0:
        raise RuntimeError(f"f'' at the critical minimum is not positive ({kappa_nat:g})")
    err = _errors(perfect, rc, m0, kappa_nat, xtol)
    coef = exp.coefficients
    kappa_tosc = kappa_nat * exp.t_osc**2
    k_unit = exp.t_osc**2 if exp.time_unit == "t_osc" else 1.0
    c = coef["a0"] * exp.t_osc / np.sqrt(kappa_tosc)
    z = traj.reduced(t_star)
    fo = None
    if exp.protocol == "adiabatic":
        fo = adiabatic_start(perfect, rc).free_oscillation
    return CriticalRate(
        rate=rc * scale,
        rate_natural=rc,
        kappa=kappa_nat * k_unit,
        kappa_natural=kappa_nat,
        kappa_t_osc=kappa_tosc,
        c=float(c),
        t_star=t_star / scale,
        mu_at_t_star=float(traj.mu(t_star)),
        psi_s_at_t_star=float(z[0]),
        a0=coef["a0"],
        trajectory=traj,
        min_f_bracket=err.pop("min_f_bracket"),
        experiment=exp.replace(rate=rc * scale, dalpha=0.0, psi_a0=0.0, window="to-snap"),
        errors={
            "rate": err["rate"] * scale,
            "kappa": err["kappa"] * k_unit,
            "c": float(0.5 * c * err["kappa"] / kappa_nat),
        },
        error_budget={k: v * scale for k, v in err["budget"].items()},
        rate_all=tuple(r * scale for r in roots),
        growth_intervals=_growth_intervals(roots, scan, scale),
        search_range=search,
        scan=scan,
        scan_step=None if scan is None else scan.step_inverse_rate / scale,
        free_oscillation=fo,
    )


def _errors(perfect: Experiment, rc: float, m0: float, kappa: float, xtol: float) -> dict:
    """Error estimates of r_c and κ̂ (natural time) by refinement.

    ``m'(r_c)`` from a centred difference (±1e-6 relative); the shifts of the root under the
    tighter tolerances of :meth:`Experiment.tightened` (a hundredfold) and (adiabatic) under
    the previous start are ``Δm / m'``. The tolerance part is doubled (:data:`SAFETY`, the rule
    of :meth:`Experiment.estimated_error`): DOP853's global error is not monotonic in the
    tolerance, so the shift alone can underestimate it.
    """
    dr = 1e-6 * rc
    probe = _fast_probe(perfect)
    m_lo = probe(rc - dr)[0]
    m_hi, k_hi = probe(rc + dr)
    slope = (m_hi - m_lo) / (2 * dr)
    m_tight, k_tight = probe(rc, tight=True)
    budget = {
        "tolerance": SAFETY * abs(m_tight - m0) / abs(slope),
        "root": xtol + abs(m0 / slope),
    }
    k_start = kappa
    if perfect.protocol == "adiabatic":
        prev = adiabatic_start(perfect, rc).previous
        if prev is not None:
            m_start, k_start = probe(rc, y0=prev)
            budget["start"] = abs(m_start - m0) / abs(slope)
    rate_err = float(sum(budget.values()))
    dk_dr = (k_hi - kappa) / dr
    kappa_err = SAFETY * abs(k_tight - kappa) + abs(k_start - kappa) + abs(dk_dr) * rate_err
    return {
        "rate": rate_err,
        "kappa": float(kappa_err),
        "budget": budget,
        "min_f_bracket": (m_lo, m_hi),
    }
