"""The dynamics section of the main job (``vmtruss run``): its scene table and its computation.

Scene table ``[dynamics]`` (every key optional; rates are per ``t_osc``, the paper's unit):

=================  =====================================  =================================
key                meaning                                default
=================  =====================================  =================================
``model_level``    "linear", "quartic", "exact"           chosen by the engine
``protocol``       "rest", "slow-manifold", "adiabatic",  "adiabatic"
                   "ramp"
``mu0``            initial end-shortening (> μ_c)         0.35
``dalpha``         list of imperfections δα̂ (each > 0)    [0.001]
``gamma``          list of γ = ψ_A⁰/δα̂ (each >= 0)        [0.0, 1.0, 10.0]
``rate_min``       smallest rate, per t_osc               0.02
``rate_max``       largest rate, per t_osc                2.0
``n_rates``        number of log-spaced rates             24
``nphase``         phases of the envelope (γ > 0)         8
``window``         a named window (``WINDOWS``)            "first-stroke"
``method``         "auto", "fast", "reference"            chosen by the engine
``rtol``           integrator relative tolerance          chosen (1e-9 without a target)
``critical_mu0``   μ0 values of the critical-rate scan    [0.3, 0.35, 0.4, 0.5, 0.6, 0.8]
``quantities``     what to compute: any of                all three
                   "critical_points", "critical_rate",
                   "amplification"
=================  =====================================  =================================

:func:`study` computes the section (statics, the critical rate per protocol and against μ0,
the amplification curves) and returns a :class:`DynamicsStudy`; :mod:`truss.report` draws it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import statics
from ..dynamics import (
    CRITICAL_RATE_METHOD,
    DEFAULT_WINDOW,
    PROTOCOLS,
    WINDOWS,
    available_models,
    critical_rate,
)
from ..engine import Outcome, answer
from ..sweeps import sweep
from ..validation import (
    RATE_RANGE_T_OSC,
    ParameterError,
    as_choice,
    as_in_range,
    as_int_in_range,
    check_distinct,
    check_scene_types,
)
from ._base import Context, Section
from ._quantities import AMPLIFICATION, CRITICAL_POINTS, CRITICAL_RATE
from ._statics import critical_points_outcome

__all__ = [
    "DEFAULTS",
    "SECTION",
    "AmplificationCurve",
    "CriticalScan",
    "DynamicsStudy",
    "critical_rate_answer",
]

DEFAULTS = {
    "model_level": "linear",
    "protocol": "adiabatic",
    "mu0": 0.35,
    "dalpha": [0.001],
    "gamma": [0.0, 1.0, 10.0],
    "rate_min": 0.02,
    "rate_max": 2.0,
    "n_rates": 24,
    "nphase": 8,
    "window": DEFAULT_WINDOW,
    "method": "auto",
    "rtol": 1e-9,
    "critical_mu0": [0.3, 0.35, 0.4, 0.5, 0.6, 0.8],
    "quantities": ["critical_points", "critical_rate", "amplification"],
}

#: The quantities the section can compute (``quantities``), see :data:`truss.sections.QUANTITIES`.
SECTION_QUANTITIES = tuple(q.name for q in (CRITICAL_POINTS, CRITICAL_RATE, AMPLIFICATION))


def _as_list(prefix, key, value, check):
    if isinstance(value, int | float) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not value:
        raise ParameterError(f"{prefix}.{key} must be a non-empty list of numbers (got {value!r})")
    if len(value) > 20:
        raise ParameterError(f"{prefix}.{key} must have at most 20 entries (got {len(value)})")
    out = [check(f"{prefix}.{key}[{i}]", v) for i, v in enumerate(value)]
    return check_distinct(f"{prefix}.{key}", out)


def _validate(table: dict, prefix: str = "dynamics") -> dict:
    """Check the ``[dynamics]`` table of a scene and fill the defaults.

    Raises
    ------
    ParameterError
        Unknown key, wrong type or value out of range, naming ``prefix.key``.
    """
    if not isinstance(table, dict):
        raise ParameterError(f"{prefix} must be a table")
    for key in table:
        if key not in DEFAULTS:
            raise ParameterError(
                f"{prefix}.{key} is not a known key (allowed: {', '.join(sorted(DEFAULTS))})"
            )
    check_scene_types(table, DEFAULTS, prefix)
    out = {**DEFAULTS, **table}
    p = prefix
    out["model_level"] = as_choice(
        f"{p}.model_level", out["model_level"], ("linear", "quartic", "exact")
    )
    out["protocol"] = as_choice(f"{p}.protocol", out["protocol"], PROTOCOLS)
    out["window"] = as_choice(f"{p}.window", out["window"], WINDOWS)
    out["method"] = as_choice(f"{p}.method", out["method"], ("auto", "fast", "reference"))
    out["mu0"] = as_in_range(f"{p}.mu0", out["mu0"], 0.26, 2.0)
    out["dalpha"] = _as_list(
        p, "dalpha", out["dalpha"], lambda n, v: as_in_range(n, v, 0.0, 0.5, lo_open=True)
    )
    out["gamma"] = _as_list(p, "gamma", out["gamma"], lambda n, v: as_in_range(n, v, 0.0, 1000.0))
    out["rate_min"] = as_in_range(f"{p}.rate_min", out["rate_min"], *RATE_RANGE_T_OSC)
    out["rate_max"] = as_in_range(f"{p}.rate_max", out["rate_max"], *RATE_RANGE_T_OSC)
    if not out["rate_max"] > out["rate_min"]:
        raise ParameterError(
            f"{p}.rate_max must be > {p}.rate_min (got {out['rate_max']} <= {out['rate_min']})"
        )
    out["n_rates"] = as_int_in_range(f"{p}.n_rates", out["n_rates"], 2, 400)
    out["nphase"] = as_int_in_range(f"{p}.nphase", out["nphase"], 1, 64)
    out["rtol"] = as_in_range(f"{p}.rtol", out["rtol"], 1e-13, 1e-4)
    out["critical_mu0"] = _as_list(
        p, "critical_mu0", out["critical_mu0"], lambda n, v: as_in_range(n, v, 0.26, 2.0)
    )
    wanted = out["quantities"]
    if not isinstance(wanted, list) or not wanted:
        raise ParameterError(f"{p}.quantities must be a non-empty list (got {wanted!r})")
    out["quantities"] = check_distinct(
        f"{p}.quantities",
        [as_choice(f"{p}.quantities[{i}]", q, SECTION_QUANTITIES) for i, q in enumerate(wanted)],
    )
    # what the scene fixed; the rest the engine chooses (truss.engine)
    out["_fixed"] = {
        "model": table.get("model_level"),
        "method": None if table.get("method", "auto") == "auto" else table["method"],
        "rtol": table.get("rtol"),
    }
    return out


@dataclass(frozen=True)
class CriticalScan:
    """The critical rate against the start μ0 for one protocol (NaN where there is none).

    Attributes
    ----------
    protocol : str
    mu0 : ndarray
        Starts μ0 (dimensionless).
    rate, kappa_t_osc, c : ndarray
        ``|μ̇|_c`` per t_osc, κ = f''(t*) per t_osc² and c of each start.
    """

    protocol: str
    mu0: np.ndarray
    rate: np.ndarray
    kappa_t_osc: np.ndarray
    c: np.ndarray


@dataclass(frozen=True)
class AmplificationCurve:
    """The phase envelope of ``max|ψ_A|`` against the rate, for one δα̂ and one γ.

    Attributes
    ----------
    dalpha, gamma, psi_a0 : float
        Imperfection δα̂, γ and the precursor amplitude ψ_A⁰ = γ δα̂.
    phases : ndarray
        Precursor phases (radians) of the envelope (one, 0, when ψ_A⁰ = 0).
    envelope : ndarray
        ``max|ψ_A|`` maximised over the phases, per rate.
    best_phase : ndarray
        The phase of that maximum, per rate.
    """

    dalpha: float
    gamma: float
    psi_a0: float
    phases: np.ndarray
    envelope: np.ndarray
    best_phase: np.ndarray


@dataclass(frozen=True)
class DynamicsStudy:
    """The results of the dynamics section of a scene (rates per t_osc).

    Attributes
    ----------
    model_level, protocol : str
        The model level and start protocol of the amplification curves.
    mu0 : float
        Their start, and that of :attr:`critical`.
    critical_points : truss.statics.CriticalPoints
    periods : tuple of dict
        :func:`truss.statics.oscillation_periods` at μ = 1/4 (quartic model).
    branches : tuple of (float, truss.statics.Branch)
        The inverted branch (quartic model) for δα̂ = 0 and each δα̂ of the scene.
    critical : dict of str to CriticalRate
        The critical rate at ``mu0``, per protocol.
    scans : tuple of CriticalScan
        The critical rate against μ0, per protocol.
    rates : ndarray
        The rates of the amplification curves.
    curves : tuple of AmplificationCurve
        One per (δα̂, γ), δα̂ outermost.
    curves_method : str
        ``"fast"`` (compiled core) or ``"reference"`` (SciPy).
    choices : tuple of truss.engine.Choice
        How the critical points, the adiabatic critical rate and the curves were obtained.
    """

    model_level: str
    protocol: str
    mu0: float
    critical_points: statics.CriticalPoints
    periods: tuple
    branches: tuple
    critical: dict
    scans: tuple
    rates: np.ndarray
    curves: tuple
    curves_method: str
    choices: tuple = ()


#: Tolerances of the critical rate at the section's μ0, and of the scan against μ0.
_TOL_AT_MU0 = {"rtol": 1e-11, "atol": 1e-13, "xtol": 1e-10}
_TOL_SCAN = {"rtol": 1e-10, "atol": 1e-12, "xtol": 1e-9}


def _study(config: dict, context: Context) -> DynamicsStudy:
    """Compute the dynamics section: statics, critical rates and amplification curves.

    Parameters
    ----------
    config : dict
        A validated ``[dynamics]`` table.
    context : Context
        The scene's truss (``beta``, ``l0c``, ``t_osc``, ``alpha``) and accuracy targets; each
        quantity (critical points, the adiabatic critical rate, the amplification curves) is
        computed on the rung, method and tolerance the engine picks for it
        (:mod:`truss.engine`), recorded in :attr:`DynamicsStudy.choices`.
    """
    accuracy, truss = context.accuracy, context.truss
    fixed = config["_fixed"]
    choices = []
    wanted = config["quantities"]
    cp = None
    if "critical_points" in wanted:
        outcome, ch = answer(
            accuracy.request(CRITICAL_POINTS),
            lambda att, sub: critical_points_outcome(
                att, sub, beta=truss["beta"], l0c=truss["l0c"]
            ),
        )
        choices.append(ch)
        found = outcome.payload[1]
        cp = found if isinstance(found, statics.CriticalPoints) else None
    if cp is None:  # the reduced model's closed forms, which the section tabulates
        cp = statics.critical_points(beta=truss["beta"], l0c=truss["l0c"])
    periods = statics.oscillation_periods(0.25, model="quartic", **truss)
    branches = tuple((da, _inverted_branch(da, truss)) for da in [0.0, *config["dalpha"]])
    critical, scans = {}, ()
    if "critical_rate" in wanted:
        adiabatic, ch = critical_rate_answer(
            accuracy,
            mu0=config["mu0"],
            protocol="adiabatic",
            truss=truss,
            default_rtol=_TOL_AT_MU0["rtol"],
        )
        choices.append(ch)
        critical = {
            p: adiabatic
            if p == "adiabatic"
            else critical_rate(mu0=config["mu0"], protocol=p, **truss, **_TOL_AT_MU0)
            for p in PROTOCOLS
        }
        scans = tuple(_critical_scan(p, config["critical_mu0"], truss) for p in PROTOCOLS)
    rates = np.geomspace(config["rate_min"], config["rate_max"], config["n_rates"])
    curves, method, level = (), None, fixed["model"]
    if "amplification" in wanted:
        req = accuracy.request(
            AMPLIFICATION,
            model=fixed["model"],
            method=fixed["method"],
            rtol=fixed["rtol"],
            default_rtol=config["rtol"],
        )
        outcome, ch = answer(
            req, lambda att, sub: _curves_outcome(att, sub, rates, config, truss, context.step)
        )
        choices.append(ch)
        curves, method, level = outcome.payload
    return DynamicsStudy(
        model_level=level,
        protocol=config["protocol"],
        mu0=config["mu0"],
        critical_points=cp,
        periods=tuple(periods),
        branches=branches,
        critical=critical,
        scans=scans,
        rates=rates,
        curves=curves,
        curves_method=method,
        choices=tuple(choices),
    )


def critical_rate_answer(accuracy, *, mu0: float, protocol: str, truss: dict, default_rtol: float):
    """The critical rate from ``mu0`` under ``protocol`` through the engine.

    Parameters
    ----------
    accuracy : truss.engine.Targets
        The scene's targets (the ``critical_rate`` one sets the tolerance).
    mu0 : float
        The start (dimensionless end-shortening).
    protocol : str
        The start protocol.
    truss : dict
        ``beta``, ``l0c``, ``t_osc``.
    default_rtol : float
        The tolerance without a target.

    Returns
    -------
    (CriticalRate, truss.engine.Choice)
    """

    def compute(attempt, subset):
        rtol = attempt.rtol
        cr = critical_rate(
            mu0=mu0,
            protocol=protocol,
            model=attempt.model,
            **truss,
            rtol=rtol,
            atol=1e-2 * rtol,
            xtol=max(1e-12, 0.1 * rtol),
        )
        return Outcome(
            values=np.array([cr.rate]), integration_error=np.array([cr.errors["rate"]]), payload=cr
        )

    req = accuracy.request(
        CRITICAL_RATE,
        paths=("scipy-DOP853",),
        method_label=CRITICAL_RATE_METHOD,
        default_rtol=default_rtol,
        rtol_max=1e-6,
    )
    outcome, choice = answer(req, compute)
    return outcome.payload, choice


def _curves_outcome(attempt, subset, rates, config, truss, step=None):
    """The engine's ``compute`` of the amplification curves (flat points: curve-major)."""
    method = attempt.method
    if method == "fast" and not _fast_ok("fast", attempt.model):
        method = "reference"
    cases = [(da, g) for da in config["dalpha"] for g in config["gamma"]]
    n = len(rates)
    wanted = np.arange(len(cases) * n) if subset is None else np.asarray(subset)
    curves, values, errors, rate_of = [], [], [], []
    for ic, (da, g) in enumerate(cases):
        idx = wanted[(wanted >= ic * n) & (wanted < (ic + 1) * n)] - ic * n
        if idx.size == 0:
            continue
        curve, err = _amplification(rates[idx], da, g, config, truss, method, attempt)
        curves.append(curve)
        values.append(curve.envelope)
        errors.append(err)
        rate_of.append(rates[idx])
        if step is not None:  # one step per curve
            step(ic + 1, len(cases))
    values = np.concatenate(values)
    return Outcome(
        values=values,
        integration_error=np.concatenate(errors),
        indicators={"max_abs_psi_a": values, "rate": np.concatenate(rate_of)},
        payload=(tuple(curves), method, attempt.model),
    )


def _inverted_branch(dalpha: float, truss: dict):
    b, l0c = truss["beta"], truss["l0c"]
    return statics.branch(
        0.45, mu_min=0.2, mu_max=0.46, dalpha=dalpha, model="quartic", beta=b, l0c=l0c
    )


def _critical_scan(protocol: str, mu0s, truss: dict) -> CriticalScan:
    mu0s = np.asarray(mu0s, dtype=float)
    found = []
    for m0 in mu0s:
        try:
            found.append(critical_rate(mu0=float(m0), protocol=protocol, **truss, **_TOL_SCAN))
        except (RuntimeError, ParameterError):  # no critical rate for this start
            found.append(None)

    def column(name):
        return np.array([np.nan if cr is None else getattr(cr, name) for cr in found])

    return CriticalScan(protocol, mu0s, column("rate"), column("kappa_t_osc"), column("c"))


def _fast_ok(method: str, model_level: str) -> bool:
    if method == "reference":
        return False
    try:
        ok = model_level in available_models()
    except ParameterError:  # truss._odecore is not built: use the reference path
        ok = False
    if method == "fast" and not ok:
        raise ParameterError("dynamics.method = 'fast' but the compiled fast path is not built")
    return ok


def _amplification(rates, dalpha, gamma, config, truss, method, attempt):
    """One phase-envelope curve and the integration error of its envelope (absolute)."""
    psi_a0 = gamma * dalpha
    nph = config["nphase"] if psi_a0 > 0 else 1
    phases = np.linspace(0, 2 * np.pi, nph, endpoint=False)
    extra = {"alpha": attempt.alpha} if attempt.model == "exact" else {}
    if attempt.integrator is not None:
        extra["integrator"] = attempt.integrator
    grid = sweep(
        rate=rates,
        phase=phases,
        dalpha=dalpha,
        psi_a0=psi_a0,
        mu0=config["mu0"],
        protocol=config["protocol"],
        model=attempt.model,
        **truss,
        **extra,
        time_unit="t_osc",
        window=config["window"],
        rtol=attempt.rtol,
        atol=attempt.rtol * 1e-3,
        method=method,
        n_workers=None if method == "fast" else 1,
        progress=False,
    )
    vals = grid["max_abs_psi_a"].values[:, 0, 0, :]  # (rate, phase)
    errs = grid["max_abs_psi_a_error"].values[:, 0, 0, :]
    best_i = np.argmax(vals, axis=1)
    rows = np.arange(len(rates))
    curve = AmplificationCurve(dalpha, gamma, psi_a0, phases, vals.max(axis=1), phases[best_i])
    return curve, errs[rows, best_i]


#: The ``[dynamics]`` section.
SECTION = Section("dynamics", _validate, _study)
