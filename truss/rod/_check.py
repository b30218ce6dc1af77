"""Truss-versus-rod check: matched scenarios run in both models, side by side.

Matching: the same α (the rod's clamp angle; the reduced truss is the α → 0 limit), δα̂, μ0,
rate |μ̇| in the same time unit (per t* for the rod, per t_osc for the truss: both are the
period of the natural state's lowest mode at μ = 1/4), the same sudden start from rest with
both ends moving symmetrically (truss protocol "rest"), and the same precursor amplitude.

θ ↔ ψ_A: the rod's midpoint angle θ and the truss's ψ_A = θ_A/α are different geometric
objects; the map used is linear, θ ≈ c α ψ_A, with c measured from the static response to the
imperfection of the inverted state at μ0 in both models (:func:`mapping_factor`); c is also
reported at μ = 0.27 to show how much it varies along the branch. 𝒜 = θ_max/θ_osc is
independent of c; the growth is reported raw (rod: θ_max/δα; truss: ψ_A,max/δα̂ = θ_A,max/δα)
and mapped (c × truss).

Window: by default the rod's θ_max is taken up to the end of the snap motion ("snap": the first
maximum of h after its upward zero crossing) and the truss's max|ψ_A| over the same stroke
("first-stroke": the first maximum of ψ_S after the snap); the rod's "through-snap" is
compared with the truss's "through-snap", "to-snap" with "to-snap". The rod's asymmetry peaks
after h crosses zero, so "to-snap" misses it (𝒜_rod ≈ 1); after the snap the rod's natural
state has a 2:1 internal resonance (symmetric period 0.0544, antisymmetric 0.1086 L²√(ρA/B))
that parametrically pumps the asymmetry within one t*, which the truss (periods 9.48 and 8.58)
does not have, so the rod's "through-snap" measures different physics.

Precursor pulse: the rod's horizontal body force acts for half a period of the lowest
antisymmetric mode, at fixed μ0 (ends held), which puts the precursor mostly into that mode; an
impulsive pulse also excites the higher antisymmetric modes, whose large midpoint slopes inflate
θ_osc without being amplified. The force is scaled in :func:`check` by ``force`` (B/L³).

Precursor phase: for the rod it is set by holding the ends at μ0 for a fraction k/n of the
antisymmetric period after the pulse (so μ0 is the same in every run; the paper instead shifts
μ0, which at |μ̇| ~ 0.25 would move μ0 by ~0.5), for the truss by the initial phase; both report
the envelope (max over the phases).

Calibrated comparison: :func:`check` also returns ``calibration`` (the truss fitted to this
rod, :func:`truss.rod.calibrate`), ``validity`` (the like-for-like map of
:func:`truss.rod.validity_map` on a small grid: rows with rate, dalpha, gamma, model, quantity,
rod, rod_error, truss, rel_diff, grade) and ``time_unit_effect`` (the same map for the quartic
truss at γ = 0 with each choice of the time-unit mode).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from .. import dynamics, statics
from ..codegen import MODELS
from ..constants import BETA, L0C, T_STAR
from ..validation import ParameterError, as_choice, as_in_range, as_int_in_range, as_positive
from ._calibration import MIN_NODES as CALIBRATION_MIN_NODES
from ._calibration import TIME_UNIT_MODES, calibrate
from ._core import RodWarning
from ._model import ArchSpec, Protocol
from ._run import (
    antisymmetric_period,
    arch_equilibrium,
    critical_mu,
    fold_mu,
    inverted_branch,
    run,
)
from ._shallow import shallow_bifurcation, shallow_fold
from ._validity import _warn_once, grade_table, validity_map

__all__ = ["compare_with_truss", "mapping_factor", "CHECK_DEFAULTS"]

#: The truss experiment of the check where it differs from :class:`truss.Experiment`'s defaults.
CHECK_DEFAULTS = {"protocol": "rest"}


def mapping_factor(
    arch: ArchSpec,
    mu: float = 0.35,
    *,
    dalpha: float = 1e-3,
    model: str = "linear",
    beta: float = BETA,
    l0c: float = L0C,
) -> dict:
    """c in θ_rod ≈ c α ψ_A, from the static response to a small imperfection at μ.

    Returns ``{"c", "rod_theta_per_dalpha" (θ/δα), "truss_psi_a_per_dalpha" (ψ_A/δα̂)}``.
    """
    a = ArchSpec(**{**arch.__dict__, "dalpha": dalpha})
    if mu >= 0.35:
        th = arch_equilibrium(a, mu)["theta"] / (a.alpha * dalpha)
    else:  # continued from μ = 0.35 (Newton from the shallow shape can fail near the fold)
        path = inverted_branch(a, list(np.linspace(0.35, mu, 9)))
        if len(path["mu"]) < 9:
            raise ParameterError(f"the rod's inverted branch does not reach mu = {mu:g}")
        th = float(path["theta"][-1]) / (a.alpha * dalpha)
    eq = statics.equilibrium(mu, dalpha=dalpha, model=model, beta=beta, l0c=l0c)
    psi = float(eq.q[1]) / dalpha
    return {"c": th / psi, "rod_theta_per_dalpha": th, "truss_psi_a_per_dalpha": psi}


def _rod_envelope(arch, proto_kw, n_phase, t_a):
    """Max of θ_max over n_phase precursor phases: the pulse acts for 0 < t ≤ T_p at fixed μ0
    and the ends are held for t_hold = T_p + k T_A / n_phase (k = 0..n_phase−1, T_A the
    antisymmetric period at μ0) before the unloading starts, so the phase of the precursor at
    the start of the unloading runs over one period while μ0 stays fixed (the analogue of the
    truss's initial phase)."""
    best = None
    pulse = proto_kw.get("force_duration", 0.0) if proto_kw.get("force", 0.0) else 0.0
    for k in range(n_phase):
        r = run(arch, Protocol(**{**proto_kw, "t_hold": pulse + k * t_a / n_phase}))
        if best is None or r.theta_max > best.theta_max:
            best = r
    return best


@dataclass(frozen=True)
class _Setup:
    """The matched set-up of a check: the arch, the truss experiment, the rod protocol."""

    arch: ArchSpec
    truss: dynamics.Experiment
    rod: dict  # Protocol keywords shared by every rod run
    t_a: float  # antisymmetric period of the rod at μ0 (t*)
    n_phase: int
    force: float

    def truss_run(self, rate, *, dalpha=0.0, psi_a0=0.0) -> dict:
        """max|ψ_A| (phase envelope over 8 phases when ψ_A⁰ > 0) and μ at the snap."""
        exp = self.truss.replace(rate=rate, dalpha=dalpha, psi_a0=psi_a0)
        if psi_a0 > 0:
            env = dynamics.phase_envelope(exp, nphase=8, refine=False)
            res = dynamics.simulate(exp.replace(phase=env.best_phase))
            return {"max_abs_psi_a": env.envelope, "mu_snap": float(res.mu_snap)}
        res = dynamics.simulate(exp)
        return {"max_abs_psi_a": float(res.max_abs_psi_a), "mu_snap": float(res.mu_snap)}

    def rod_envelope(self, arch, rate, force):
        kw = {**self.rod, "rate": rate, "force": force, "force_duration": 0.5 * self.t_a}
        return _rod_envelope(arch, kw, self.n_phase, self.t_a)


def compare_with_truss(
    experiment=None,
    /,
    *,
    alpha: float = 0.1,
    n_nodes: int = 61,
    extensibility: float = 1e-7,
    dt: float = 0.005,
    rates=(0.05, 0.1, 0.25, 0.5, 1.0),
    force: float = 2.0,
    forces=(0.5, 1.0, 2.0, 4.0),
    dalpha_growth=(0.001, 0.1),
    dalpha_fixed: float = 0.001,
    rate_fixed: float = 0.1,
    n_phase: int = 6,
    t_star: float = T_STAR,
    window: str = "snap",
    time_unit_mode: str = "antisymmetric",
    validity_rates=(0.1, 0.5),
    validity_dalphas=(0.01,),
    validity_gammas=(0.0, 1.0),
    validity_models=MODELS,
    validity_phases: int = 2,
    **kwargs,
) -> dict:
    """Run the matched scenarios; returns a JSON-able dict (see the module docstring).

    Parameters
    ----------
    experiment : truss.Experiment, optional
        The truss side: its model, β, L0C, t_osc and μ0 (shared with the rod) are used; the
        protocol is the sudden start from rest of both models, the rate, imperfection,
        precursor and window are those of each scenario. Default: built from ``kwargs``
        (``mu0``, ``model``, ``beta``, ``l0c``, ``t_osc``, tolerances, ``method``).
    alpha, n_nodes, extensibility
        The rod's clamp angle (rad), nodes and EA-relative extensibility (:class:`ArchSpec`).
    dt : float
        The rod's time step in units of the paper's t* = 0.108 L²√(ρA/B), whatever ``t_star``.
    rates : sequence of float
        |μ̇| per t* (rod) = per t_osc (truss).
    force, forces : float, sequence of float
        Body force F of the rod's precursor pulse (B/L³; duration half an antisymmetric period,
        at fixed μ0); the truss precursor amplitude is ψ_A⁰ = θ_osc,rod / (c α).
    dalpha_growth, dalpha_fixed, rate_fixed : float
        Imperfections of the growth scenario; δα̂ and rate of the θ_max-against-θ_osc scenario.
    n_phase : int
        Precursor phases of the rod's envelope.
    t_star : float
        The rod's time unit in L²√(ρA/B): 0.108 (the paper's, the period of the natural
        state's lowest — antisymmetric — mode at μ = 1/4) or e.g. 0.0544 (its symmetric mode,
        the mode the truss's t_osc = 9.477 measures).
    window : {"to-snap", "snap", "through-snap"}
        The rod's window of θ_max; the truss uses the same window ("first-stroke" for the
        rod's "snap").
    time_unit_mode : {"antisymmetric", "symmetric"}
        Mode whose period is the common time unit of the calibrated comparison.
    validity_rates, validity_dalphas, validity_gammas, validity_models, validity_phases
        The grid of the calibrated like-for-like map (:func:`truss.rod.validity_map`; rates
        per period of the chosen mode) and the rod's precursor phases there. The calibration
        and the map use ``max(n_nodes, 41)`` nodes (their mesh-error estimates need it).
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RodWarning)
        out = _check(experiment, kwargs, locals())
    rod_warnings = sorted({str(w.message) for w in caught if issubclass(w.category, RodWarning)})
    for w in caught:  # anything else passes through unchanged
        if not issubclass(w.category, RodWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    _warn_once(rod_warnings)
    out["rod_warnings"] = rod_warnings
    return out


def _check(experiment, kwargs, args) -> dict:
    """The body of :func:`check` (its arguments in ``args``)."""
    setup, out = _setup(experiment, kwargs, args)
    rates, dt = args["rates"], args["dt"]
    validity_rates, validity_phases = args["validity_rates"], args["validity_phases"]
    validity_dalphas, validity_gammas = args["validity_dalphas"], args["validity_gammas"]
    validity_models, time_unit_mode = args["validity_models"], args["time_unit_mode"]
    forces, dalpha_growth = args["forces"], args["dalpha_growth"]
    dalpha_fixed, rate_fixed = args["dalpha_fixed"], args["rate_fixed"]
    c = out["mapping"]["at_mu0"]["c"]
    out["amplification_vs_rate"] = _amplification_rows(setup, rates, c)
    out["growth_vs_rate"] = {f"{da:g}": _growth_rows(setup, rates, da, c) for da in dalpha_growth}
    out["theta_max_vs_theta_osc"] = {
        "dalpha": dalpha_fixed,
        "rate": rate_fixed,
        "rows": _theta_rows(setup, forces, dalpha_fixed, rate_fixed, c),
    }
    # the calibrated comparison needs >= 41 nodes (Richardson over n and 2n - 1 nodes; the
    # rod's mesh error from (n + 1)/2 nodes): a coarser check mesh is raised to 41 there
    n_cal = max(setup.arch.n_nodes, CALIBRATION_MIN_NODES)
    cal = calibrate(
        setup.arch.alpha,
        extensibility=setup.arch.extensibility,
        n_nodes=n_cal,
        mu0=setup.truss.mu0,
        time_unit_mode=time_unit_mode,
    )
    out["calibration"] = cal.as_dict()
    grid = dict(
        rates=validity_rates,
        n_nodes=n_cal,
        dt=dt,
        mu0=setup.truss.mu0,
        n_phase=validity_phases,
    )
    vm = validity_map(
        cal, dalphas=validity_dalphas, gammas=validity_gammas, models=validity_models, **grid
    )
    out["validity"] = vm["rows"]
    out["validity_settings"] = {**vm["settings"], "definitions": vm["definitions"]}
    out["validity_grades"] = grade_table(vm["rows"])
    # the chosen mode's rows are in the map already; only the other mode is run
    da0 = tuple(validity_dalphas)[0]
    out["time_unit_effect"] = {
        mode: (
            [
                r
                for r in vm["rows"]
                if r["model"] == "quartic" and r["gamma"] == 0.0 and r["dalpha"] == da0
            ]
            if mode == cal.time_unit_mode
            and "quartic" in validity_models
            and 0.0 in validity_gammas
            else validity_map(
                cal.with_time_unit(mode), dalphas=(da0,), gammas=(0.0,), models=("quartic",), **grid
            )["rows"]
        )
        for mode in TIME_UNIT_MODES
    }
    out["summary"] = _summarise(out)
    return _clean(out)


def _setup(experiment, kwargs, args):
    """Validate the arguments of :func:`check`; the set-up, its settings, statics and mapping."""
    alpha = as_in_range("alpha", args["alpha"], 0.0, math.pi / 2, lo_open=True, hi_open=True)
    n_nodes = as_int_in_range("n_nodes", args["n_nodes"], 5, 100001)
    dt = as_positive("dt", args["dt"])
    for i, r in enumerate(args["rates"]):
        as_positive(f"rates[{i}]", r)
    n_phase = as_int_in_range("n_phase", args["n_phase"], 1, 64)
    t_star = as_positive("t_star", args["t_star"])
    window = as_choice("window", args["window"], ("to-snap", "snap", "through-snap"))
    truss_window = {"to-snap": "to-snap", "snap": "first-stroke"}.get(window, "through-snap")
    truss = dynamics.as_experiment(experiment, kwargs, CHECK_DEFAULTS)
    truss = truss.replace(protocol="rest", window=truss_window, rate=None, phase=0.0)
    arch0 = ArchSpec(alpha=alpha, n_nodes=n_nodes, extensibility=args["extensibility"])
    t_a = antisymmetric_period(arch0, truss.mu0, t_star)
    rod = {
        "mu0": truss.mu0,
        "dt": dt * T_STAR / t_star,
        "loading": "symmetric",
        "t_star": t_star,
        "window": window,
    }
    setup = _Setup(arch0, truss, rod, t_a, n_phase, args["force"])
    out = {
        "settings": _settings(setup, dt, window, truss_window),
        "truss_available": True,
        "statics": _statics(arch0, truss),
        "mapping": _mapping(arch0, truss),
    }
    return setup, out


def _settings(setup: _Setup, dt, window, truss_window) -> dict:
    a, t = setup.arch, setup.truss
    return {
        "alpha": a.alpha,
        "n_nodes": a.n_nodes,
        "extensibility": a.extensibility,
        "dt_t_star": dt,
        "mu0": t.mu0,
        "rate_unit": "per t* (rod) = per t_osc (truss)",
        "truss_model": t.model,
        "beta": t.beta,
        "l0c": t.l0c,
        "t_osc": t.t_osc,
        "truss_protocol": t.protocol,
        "rod_loading": "symmetric",
        "rod_t_star": setup.rod["t_star"],
        "window_rod": window,
        "window_truss": truss_window,
        "n_phase": setup.n_phase,
    }


def _statics(arch0: ArchSpec, truss) -> dict:
    cp = statics.critical_points(beta=truss.beta, l0c=truss.l0c)
    return {
        "rod": {"mu_c": critical_mu(arch0), "mu_star": fold_mu(arch0)},
        "truss": {"mu_c": float(cp.mu_c), "mu_star": float(cp.mu_star)},
        "shallow_closed_form": {"mu_c": shallow_bifurcation()[1], "mu_star": shallow_fold()[1]},
    }


def _mapping(arch0: ArchSpec, truss) -> dict:
    kw = dict(model=truss.model, beta=truss.beta, l0c=truss.l0c)
    return {
        "at_mu0": mapping_factor(arch0, truss.mu0, **kw),
        "at_mu_0.27": mapping_factor(arch0, 0.27, **kw),
    }


def _amplification_rows(setup: _Setup, rates, c) -> list:
    """𝒜 against the rate at δα̂ = 0 (rod: phase envelope of the pulse's precursor)."""
    rows = []
    for rate in rates:
        r = setup.rod_envelope(setup.arch, rate, setup.force)
        row = {
            "rate": rate,
            "rod_theta_osc": r.theta_osc,
            "rod_theta_max": r.theta_max,
            "rod_amplification": r.amplification,
            "rod_mu_snap": r.mu_snap,
        }
        if c:
            psi0 = r.theta_osc / abs(c * setup.arch.alpha)
            tr = setup.truss_run(rate, psi_a0=psi0)
            row.update(
                truss_psi_a0=psi0,
                truss_amplification=tr["max_abs_psi_a"] / psi0,
                truss_mu_snap=tr["mu_snap"],
            )
        rows.append(row)
    return rows


def _growth_rows(setup: _Setup, rates, da, c) -> list:
    """G against the rate at θ_osc = 0 for the imperfection ``da``."""
    a = ArchSpec(**{**setup.arch.__dict__, "dalpha": da})
    rows = []
    for rate in rates:
        r = run(a, Protocol(**setup.rod, rate=rate))
        tr = setup.truss_run(rate, dalpha=da)
        g = tr["max_abs_psi_a"] / da
        rows.append(
            {
                "rate": rate,
                "rod_growth": r.growth,
                "rod_theta_max": r.theta_max,
                "rod_mu_snap": r.mu_snap,
                "truss_growth": g,
                "truss_growth_mapped": None if c is None else abs(c) * g,
                "truss_mu_snap": tr["mu_snap"],
            }
        )
    return rows


def _theta_rows(setup: _Setup, forces, dalpha_fixed, rate_fixed, c) -> list:
    """θ_max against θ_osc at fixed δα̂ and rate (the pulse force sets θ_osc)."""
    a = ArchSpec(**{**setup.arch.__dict__, "dalpha": dalpha_fixed})
    rows = []
    for f in forces:
        r = setup.rod_envelope(a, rate_fixed, f)
        row = {
            "force": f,
            "rod_theta_osc": r.theta_osc,
            "rod_theta_max": r.theta_max,
            "rod_gamma": r.theta_osc / a.delta_alpha,
        }
        if c:
            psi0 = r.theta_osc / abs(c * a.alpha)
            tr = setup.truss_run(rate_fixed, psi_a0=psi0, dalpha=dalpha_fixed)
            row.update(
                truss_psi_a0=psi0, truss_theta_max_mapped=abs(c) * a.alpha * tr["max_abs_psi_a"]
            )
        rows.append(row)
    return rows


def _ratio_stats(pairs):
    v = [a / b for a, b in pairs if a is not None and b not in (None, 0)]
    if not v:
        return None
    return {"min": float(min(v)), "max": float(max(v)), "median": float(np.median(v))}


def _summarise(out):
    s = {}
    amp = out["amplification_vs_rate"]
    s["amplification_rod_over_truss"] = _ratio_stats(
        [(r["rod_amplification"], r.get("truss_amplification")) for r in amp]
    )
    s["mu_snap_rod_minus_truss"] = [
        None if r.get("truss_mu_snap") is None else r["rod_mu_snap"] - r["truss_mu_snap"]
        for r in amp
    ]
    for k, rows in out["growth_vs_rate"].items():
        s[f"growth_rod_over_truss_mapped_dalpha_{k}"] = _ratio_stats(
            [(r["rod_growth"], r.get("truss_growth_mapped")) for r in rows]
        )
    return s


def _clean(x):
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
