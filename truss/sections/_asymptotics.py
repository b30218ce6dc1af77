"""The asymptotics section of the main job (``vmtruss run``): its scene table and computation.

Its study solves the critical equation for the scene's ``[asymptotics]`` table (c from the
truss's critical trajectory or the paper's value) and, if asked, compares it with the truss; it
returns an :class:`AsymptoticsStudy`, which :mod:`truss.report` draws.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from asymptotics import (
    CriticalEquation,
    Extremum,
    compare_trajectory,
    envelope,
    growth_vs_gamma,
    max_psi_vs_gamma,
    maxima_vs_tau_i,
    quadratic_f_error,
    solution,
    temporal_max,
)

from ..dynamics import PROTOCOLS, CriticalRate
from ..engine import Outcome, answer
from ..validation import (
    ParameterError,
    as_choice,
    as_in_range,
    as_int_in_range,
    check_distinct,
    check_scene_types,
)
from ._base import Context, Section
from ._dynamics import critical_rate_answer
from ._quantities import CRITICAL_EQUATION

__all__ = [
    "SCENE_DEFAULTS",
    "AsymptoticsStudy",
    "GammaScan",
    "LocalComparison",
    "Solutions",
    "TauIScan",
]

#: Keys of the ``[asymptotics]`` scene table and their defaults.
SCENE_DEFAULTS = {
    "c_source": "truss",
    "protocol": "adiabatic",
    "mu0": 0.35,
    "tau_i": 4.0,
    "gammas": [0.0, 0.25, 0.5, 0.75, 1.0],
    "convention": "consistent",
    "digits": None,
    "tau_end": 5.0,
    "tau_i_min": 1.5,
    "tau_i_max": 8.0,
    "n_tau_i": 53,
    "compare_truss": True,
    "dalpha": 1e-3,
    "nphase": 8,
}


def _validate(table: dict, prefix: str) -> dict:
    """Check every key of the ``[asymptotics]`` table and fill defaults.

    Raises :class:`~truss.ParameterError` naming ``prefix.key`` and the allowed range.
    """
    unknown = sorted(set(table) - set(SCENE_DEFAULTS))
    if unknown:
        raise ParameterError(
            f"{prefix}.{unknown[0]} is not a known key (allowed: {', '.join(SCENE_DEFAULTS)})"
        )
    check_scene_types(table, SCENE_DEFAULTS, prefix)
    out = {**SCENE_DEFAULTS, **table}
    p = prefix + "."
    out["c_source"] = as_choice(p + "c_source", out["c_source"], ("truss", "paper"))
    out["protocol"] = as_choice(p + "protocol", out["protocol"], PROTOCOLS)
    out["mu0"] = as_in_range(p + "mu0", out["mu0"], 0.25, 2.0, lo_open=True)
    out["convention"] = as_choice(
        p + "convention", out["convention"], ("consistent", "printed", "slow")
    )
    out["tau_i"] = as_in_range(p + "tau_i", out["tau_i"], 0.0, 30.0, lo_open=True)
    out["tau_end"] = as_in_range(p + "tau_end", out["tau_end"], 0.5, 20.0)
    out["tau_i_min"] = as_in_range(p + "tau_i_min", out["tau_i_min"], 0.0, 30.0, lo_open=True)
    out["tau_i_max"] = as_in_range(p + "tau_i_max", out["tau_i_max"], 0.0, 30.0, lo_open=True)
    if not out["tau_i_max"] > out["tau_i_min"]:
        raise ParameterError(
            f"{p}tau_i_max must be > {p}tau_i_min = {out['tau_i_min']} (got {out['tau_i_max']})"
        )
    out["n_tau_i"] = as_int_in_range(p + "n_tau_i", out["n_tau_i"], 2, 1000)
    if out["digits"] is not None:  # None: float64 unless the accuracy target needs more
        out["digits"] = as_int_in_range(p + "digits", out["digits"], 15, 200)
    out["nphase"] = as_int_in_range(p + "nphase", out["nphase"], 2, 256)
    out["dalpha"] = as_in_range(p + "dalpha", out["dalpha"], 0.0, 0.1, lo_open=True)
    if not isinstance(out["compare_truss"], bool):
        raise ParameterError(
            f"{p}compare_truss must be true or false (got {out['compare_truss']!r})"
        )
    g = out["gammas"]
    if not isinstance(g, list | tuple) or not 1 <= len(g) <= 50:
        raise ParameterError(f"{p}gammas must be a list of 1 to 50 numbers (got {g!r})")
    out["gammas"] = [as_in_range(f"{p}gammas[{k}]", x, -100.0, 100.0) for k, x in enumerate(g)]
    check_distinct(f"{p}gammas", out["gammas"])
    return out


@dataclass(frozen=True)
class Solutions:
    """φ_δα̂, φ_osc and ψ̃ = φ_δα̂ + γ φ_osc from τ = −τ_i, at the τ_i that is phase-optimal for
    the largest γ (the paper's Fig. 6a).

    Attributes
    ----------
    tau_i : float
    tau, phi_da, phi_osc : ndarray
        The solutions on a grid of τ in [−τ_i, tau_end].
    psi : tuple of (float, ndarray, Extremum)
        ψ̃ on that grid and its temporal maximum, for each γ ≠ 0.
    envelope_tau, envelope : ndarray
        The incoming/outgoing-wave envelope of |φ_osc| (NaN for |τ| <= 1, where it is not
        tight).
    envelope_start, envelope_at_argmax : float
        The envelope at τ = −τ_i and at the argmax of |φ_osc|.
    max_phi_da, max_abs_phi_osc : Extremum
        Temporal maxima of φ_δα̂ and |φ_osc|.
    phi_osc_at_argmax : float
        φ_osc (signed) at the argmax of |φ_osc|.
    """

    tau_i: float
    tau: np.ndarray
    phi_da: np.ndarray
    phi_osc: np.ndarray
    psi: tuple
    envelope_tau: np.ndarray
    envelope: np.ndarray
    envelope_start: float
    envelope_at_argmax: float
    max_phi_da: Extremum
    max_abs_phi_osc: Extremum
    phi_osc_at_argmax: float


@dataclass(frozen=True)
class TauIScan:
    """Temporal maxima against τ_i (:func:`~asymptotics.maxima_vs_tau_i`) for the consistent
    and the printed initial data, and the maximum of the slow solution (from ``tau_i_max``)."""

    tau_i: np.ndarray
    consistent: dict
    printed: dict
    slow: Extremum


@dataclass(frozen=True)
class GammaScan:
    """Phase-optimal max ψ̃ against γ (:func:`~asymptotics.max_psi_vs_gamma`), the slope of a
    linear fit (None for one γ) and, if compared, the truss's growth against γ (a dict with
    ``truss``, ``local``, ``tau_i_opt``, ``tau_i_truss``)."""

    gamma: np.ndarray
    maxima: dict
    slope: float | None
    truss: dict | None


@dataclass(frozen=True)
class LocalComparison:
    """The local theory against the truss's critical trajectory: the exact coefficient 2f/√κ̂
    against τ² (``quadratic``) and ψ_A/δα̂ of the truss against the critical equation
    (``trajectory``)."""

    quadratic: dict
    trajectory: dict


@dataclass(frozen=True)
class AsymptoticsStudy:
    """The results of the asymptotics section of a scene.

    Attributes
    ----------
    equation : CriticalEquation
        c (and κ) from the truss or the paper.
    critical_rate : truss.dynamics.CriticalRate or None
        The truss's critical trajectory (``c_source = "truss"``).
    convention : str
        Initial-data convention of :attr:`solutions` and :attr:`gamma_scan`.
    solutions : Solutions
    tau_i_scan : TauIScan
    gamma_scan : GammaScan
    local : LocalComparison or None
        Present when the truss is compared.
    """

    equation: CriticalEquation
    critical_rate: CriticalRate | None
    convention: str
    solutions: Solutions
    tau_i_scan: TauIScan
    gamma_scan: GammaScan
    local: LocalComparison | None
    choices: tuple = ()


def _study(config: dict, context: Context) -> AsymptoticsStudy:
    """Compute the asymptotics section.

    Parameters
    ----------
    config : dict
        A validated ``[asymptotics]`` table.
    context : Context
        The scene's truss (``beta``, ``l0c``, ``t_osc``) and accuracy targets: the truss's
        critical rate (the source of c and κ) and the closed-form maxima are obtained through
        the engine and listed in ``choices``.
    """
    accuracy, truss = context.accuracy, context.truss
    choices = []
    cr = None
    if config["c_source"] == "truss":
        cr, ch = critical_rate_answer(
            accuracy,
            mu0=config["mu0"],
            protocol=config["protocol"],
            truss=truss,
            default_rtol=1e-12,
        )
        choices.append(ch)
    eq = CriticalEquation.paper() if cr is None else CriticalEquation.from_critical_rate(cr)
    c, digits = eq.c, config["digits"]
    target = accuracy.target(CRITICAL_EQUATION.name)
    if target is not None:  # enough digits for the target, with two to spare
        digits = max(digits or 16, int(np.ceil(-np.log10(target))) + 2)
    conv = config["convention"]
    gam = np.asarray(config["gammas"], dtype=float)

    def compute_maxima(att, sub):
        # the closed form at the digits asked for, or float64 (att.method, the engine's choice)
        cfg = {**config, "digits": digits or 16, "method": att.method}
        mg = max_psi_vs_gamma(
            c,
            gam,
            cfg["tau_i"],
            convention=conv,
            digits=cfg["digits"],
            tau_end=cfg["tau_end"],
            method=att.method,
        )
        found = _solutions(c, float(mg["tau_i_fixed"]), cfg)
        ext = (found.max_phi_da, found.max_abs_phi_osc)
        return Outcome(
            values=np.array([e.value for e in ext]),
            integration_error=np.array([e.value_error for e in ext]),
            payload=(found, mg, cfg),
        )

    rtol = None if digits is None else 10.0**-digits
    outcome, ch = answer(accuracy.request(CRITICAL_EQUATION, rtol=rtol), compute_maxima)
    sols, mg, config = outcome.payload
    choices.append(ch)
    tau_i_scan = _tau_i_scan(c, config)
    compare = config["compare_truss"] and cr is not None
    growth = _truss_growth(cr, gam, config, truss) if compare else None
    slope = float(np.polyfit(gam, mg["max_psi"], 1)[0]) if len(gam) > 1 else None
    return AsymptoticsStudy(
        equation=eq,
        critical_rate=cr,
        convention=conv,
        solutions=sols,
        tau_i_scan=tau_i_scan,
        gamma_scan=GammaScan(gamma=gam, maxima=mg, slope=slope, truss=growth),
        local=_local(cr, config, truss) if compare else None,
        choices=tuple(choices),
    )


def _solutions(c: float, tau_i: float, config: dict) -> Solutions:
    conv, digits, tau_end = config["convention"], config["digits"], config["tau_end"]
    sol = solution(c, tau_i, convention=conv, digits=digits, method=config["method"])
    taus = np.linspace(-tau_i, tau_end, 400)
    phi_da = sol.evaluate(taus, "phi_da")
    phi_osc = sol.evaluate(taus, "phi_osc")
    da = temporal_max(sol, "phi_da", tau_end=tau_end)
    osc = temporal_max(sol, "phi_osc", tau_end=tau_end, absolute=True)
    psi = tuple(
        (g, phi_da + g * phi_osc, temporal_max(sol, "psi", gamma=g, tau_end=tau_end))
        for g in config["gammas"]
        if g != 0
    )
    env_t = np.linspace(-tau_i, tau_end, 200)
    em, ep = envelope(sol, env_t)
    env_at = envelope(sol, [osc.tau])
    return Solutions(
        tau_i=tau_i,
        tau=taus,
        phi_da=phi_da,
        phi_osc=phi_osc,
        psi=psi,
        envelope_tau=env_t,
        envelope=np.where(env_t < -1.0, em, np.where(env_t > 1.0, ep, np.nan)),
        envelope_start=float(em[0]),
        envelope_at_argmax=float((env_at[1] if osc.tau >= 0 else env_at[0])[0]),
        max_phi_da=da,
        max_abs_phi_osc=osc,
        phi_osc_at_argmax=float(sol.value("phi_osc", osc.tau)),
    )


def _tau_i_scan(c: float, config: dict) -> TauIScan:
    how = {"digits": config["digits"], "tau_end": config["tau_end"], "method": config["method"]}
    tis = np.linspace(config["tau_i_min"], config["tau_i_max"], config["n_tau_i"])
    cons = maxima_vs_tau_i(c, tis, convention="consistent", **how)
    prin = maxima_vs_tau_i(c, tis, convention="printed", **how)
    slow = solution(
        c, config["tau_i_max"], convention="slow", digits=how["digits"], method=how["method"]
    )
    slow_max = temporal_max(slow, "phi_da", tau_end=how["tau_end"])
    return TauIScan(tau_i=tis, consistent=cons, printed=prin, slow=slow_max)


def _truss_growth(cr, gam: np.ndarray, config: dict, truss: dict) -> dict:
    return growth_vs_gamma(
        cr,
        gam,
        dalpha=config["dalpha"],
        beta=truss["beta"],
        l0c=truss["l0c"],
        nphase=config["nphase"],
        digits=config["digits"],
        tau_end=config["tau_end"],
        method=config["method"],
    )


def _local(cr, config: dict, truss: dict) -> LocalComparison:
    b, l0c = truss["beta"], truss["l0c"]
    q = quadratic_f_error(cr, beta=b, l0c=l0c)
    tr = compare_trajectory(
        cr,
        dalpha=config["dalpha"],
        beta=b,
        l0c=l0c,
        digits=config["digits"],
        method=config["method"],
    )
    return LocalComparison(quadratic=q, trajectory=tr)


#: The ``[asymptotics]`` section.
SECTION = Section("asymptotics", _validate, _study)
