"""Where the calibrated truss reproduces the rod: a like-for-like map over rate × δα̂ × γ.

Every scenario is run in both models under the same definitions:

* **arch and truss**: the truss is :class:`truss.rod.Calibration`'s (β, L0C fitted to the rod's
  mesh-extrapolated μ_c and μ*; rates per period of the same mode, ``time_unit_mode``);
* **start**: sudden start from rest, both ends moving symmetrically (truss protocol
  ``"rest"``, rod ``loading="symmetric"``, ``t_ramp = 0``), from the same μ0;
* **precursor**: γ = θ_osc/δα, θ_osc half the peak-to-peak of θ over one antisymmetric period
  after the rod's pulse (a horizontal body force at fixed μ0 for half that period, scaled
  linearly from a pilot run to give the requested γ; the measured γ is reported). The truss's
  ψ_A⁰ = θ_osc/(|c(μ0)| α). Both report the phase envelope: the rod over ``n_phase`` holds of
  the ends after the pulse (k/n_phase of the antisymmetric period), the truss over 8 initial
  phases;
* **window**: the snap stroke, up to the first maximum of the symmetric coordinate after the
  snap (rod ``"snap"``: the midpoint height h; truss ``"first-stroke"``: ψ_S);
* **quantities**: θ_max (truss: |c(μ_m)| α max|ψ_A|, μ_m the μ of the truss's maximum), 𝒜 =
  θ_max/θ_osc with θ_osc = γ δα the precursor of both (γ > 0 only), G = θ_max/δα and μ_snap
  (first upward zero crossing of h, ψ_S);
* **truss error**: β and L0C moved by their calibration uncertainty, and the map's (half the
  spread of c along the branch when the maximum lies outside the tabulated branch), in
  quadrature (μ_snap: the calibration part);
* **rod error**: every rod number carries its time-step error (step doubling) plus its mesh
  error (Richardson on half as many edges), :func:`truss.rod.run` with ``accuracy`` and
  ``mesh_error``; the truss's integration error (rtol 1e-10) is negligible next to it.

Each row says where both maxima come from: ``kind_rod`` and ``kind_truss`` are ``"static"``
when the maximum of |θ| (|ψ_A|) lies at the start of its window (the initial state's, not grown
by the dynamics: fast unloading, where both models just carry the calibrated static response
and the precursor's first peak) and ``"dynamic"`` otherwise, with the instants ``t_max_rod`` and
``t_max_truss`` (from the start of the unloading, in the calibration's time unit); ``kind`` is
``"static"`` if either is (μ_snap rows: ``"dynamic"``, the snap is), ``"pre-snapped"`` if a
model snapped before the unloading started (μ_snap = μ0: a precursor that alone pushes the arch
over), with the ``reason``. Only dynamic rows are graded, ``"10%"``, ``"30%"`` or ``"fail"`` on
``|graded_diff|``, graded_diff = (truss − rod)/grade_scale, grade_scale = |rod|, for μ_snap
max(|rod|, :data:`MU_SNAP_FLOOR`) (so near μ_snap = 0 the bands are absolute: |Δμ_snap| ≤ 0.01,
0.03); the others are graded ``"static"`` or ``"pre-snapped"`` and counted apart by
:func:`grade_table`. ``rel_diff`` = (truss − rod)/|rod| is reported for every row.
``resolved`` says whether the rod's own error is below the 10 % band (a row whose rod error
exceeds it cannot be graded "10%" honestly).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import warnings

import numpy as np

from ..codegen import MODELS
from ..constants import T_STAR
from ..dynamics import phase_envelope, simulate
from ..validation import ParameterError, as_in_range, as_int_in_range, as_positive
from ._calibration import Calibration
from ._core import RodSolverError, RodWarning
from ._model import ArchSpec, Protocol
from ._run import antisymmetric_period, run

__all__ = ["VALIDITY_QUANTITIES", "grade", "validity_map"]

VALIDITY_QUANTITIES = ("theta_max", "amplification", "growth", "mu_snap")
#: Truss phases of the precursor envelope.
TRUSS_PHASES = 8


def grade(rel_diff) -> str:
    """ "10%", "30%" or "fail" for a relative difference (None: "undefined")."""
    if rel_diff is None or not math.isfinite(rel_diff):
        return "undefined"
    d = abs(rel_diff)
    return "10%" if d <= 0.1 else ("30%" if d <= 0.3 else "fail")


def _rod_side(cal: Calibration, arch: ArchSpec, base: dict, gamma: float, n_phase: int, t_a):
    """The rod's values (with errors) for one scenario; the best precursor phase if γ > 0.

    The pulse's force is scaled from a pilot run of the perfect arch (δα̂ = 0, so θ_osc is the
    precursor alone, without the drift of θ under the imperfection): the precursor amplitude
    is then γ δα by linearity, in every phase (the ends are held, the oscillation is free)."""
    proto = Protocol(**base)
    if gamma > 0:
        pulse = 0.5 * t_a
        perfect = dataclasses.replace(arch, dalpha=0.0)
        pilot = run(perfect, Protocol(**base, force=1.0, force_duration=pulse, t_hold=pulse))
        force = gamma * arch.delta_alpha / pilot.theta_osc
        best = None
        for k in range(n_phase):
            p = Protocol(
                **base, force=force, force_duration=pulse, t_hold=pulse + k * t_a / n_phase
            )
            r = run(arch, p)
            if best is None or r.theta_max > best.theta_max:
                best, proto = r, p
    # accuracy 0.5: exactly one step doubling, whose estimate is reported
    return run(arch, proto, accuracy=0.5, mesh_error=True)


def _truss_side(cal: Calibration, model: str, rate, dalpha, psi0, mu0) -> dict:
    """max|ψ_A| (phase envelope if ψ_A⁰ > 0), μ_snap, the μ of the maximum and the relative
    change of max|ψ_A| when β or L0C moves by its calibration uncertainty (in quadrature)."""
    exp = cal.experiment(
        rate=rate,
        mu0=mu0,
        dalpha=dalpha,
        psi_a0=psi0,
        protocol="rest",
        window="first-stroke",
        model=model,
        alpha=cal.alpha if model == "exact" else None,
        method="fast",
        error_estimate=False,
    )
    if psi0 > 0:
        env = phase_envelope(exp, nphase=TRUSS_PHASES, refine=False)
        exp = exp.replace(phase=env.best_phase)
    res = simulate(exp)
    mu_m = mu0 - rate * res.t_max  # "rest": μ = μ0 − rate t (t in the calibrated unit)
    v = float(res.max_abs_psi_a)
    rel = d_snap = 0.0
    for field, m in (("beta", cal.beta), ("l0c", cal.l0c)):
        if m.error > 0:
            other = simulate(exp.replace(**{field: m.value + m.error}))
            rel = math.hypot(rel, (other.max_abs_psi_a - v) / v if v else 0.0)
            d_snap = math.hypot(d_snap, other.mu_snap - res.mu_snap)
    return {
        "max_abs_psi_a": v,
        "t_max": float(res.t_max),
        "mu_snap": res.mu_snap,
        "mu_m": mu_m,
        "cal_rel": rel,
        "mu_snap_error": d_snap,
    }


def _map_rel_error(cal: Calibration, mu_m: float) -> float:
    """Relative uncertainty of c(μ_m): 0 inside the tabulated branch (interpolated); half the
    spread of c along the branch outside it (after the fold the map is held constant, and the
    natural state's map is not tabulated)."""
    lo, hi = float(cal.map_mu.min()), float(cal.map_mu.max())
    return 0.0 if lo <= mu_m <= hi else 0.5 * cal.map_spread


#: Absolute floor of the μ_snap grade's scale: μ_snap is graded on (truss − rod) / max(|rod|,
#: MU_SNAP_FLOOR), so near μ_snap = 0 (fast unloading) the bands are absolute, |Δμ_snap| ≤
#: 0.01 for "10%" and ≤ 0.03 for "30%", instead of a relative difference that diverges.
MU_SNAP_FLOOR = 0.1
#: A maximum this close to the start of its window (in the calibration's time unit) is "static":
#: the largest |θ| (|ψ_A|) is the initial state's, not grown by the dynamics.
STATIC_TOLERANCE = 1e-6

DEFINITIONS = {
    "window": "snap stroke: rod 'snap' (to the first maximum of h after the snap), "
    "truss 'first-stroke' (to the first maximum of psi_S after the snap)",
    "start": "sudden start from rest, symmetric end motion",
    "gamma": "theta_osc / (alpha dalpha), theta_osc the half peak-to-peak of theta over "
    "one antisymmetric period after the rod's pulse on the perfect arch (the precursor "
    "alone); gamma_measured: the same on the imperfect arch (drift included)",
    "amplification": "theta_max / theta_osc with theta_osc = gamma alpha dalpha (both)",
    "truss_error": "calibration (beta, L0C moved by their uncertainty) and map (half "
    "the spread of c along the branch where the maximum lies outside it) in quadrature; "
    "for mu_snap the calibration part only",
    "theta_max_truss": "|c(mu_m)| alpha max|psi_A|, mu_m the mu of the maximum",
    "rel_diff": "(truss - rod) / |rod|",
    "graded_diff": "(truss - rod) / grade_scale; grade_scale = |rod|, for mu_snap "
    f"max(|rod|, {MU_SNAP_FLOOR}) (absolute bands near mu_snap = 0)",
    "grade": "'10%' if |graded_diff| <= 0.1, '30%' if <= 0.3, else 'fail'; 'static' (not "
    "graded) where a maximum lies at the start of its window; 'pre-snapped' (not graded) where "
    "a model snapped before the unloading started (mu_snap = mu0)",
    "kind": "for theta_max, amplification and growth: 'dynamic' if both maxima come from the "
    "dynamics, 'static' if either lies at the start of its window (kind_rod, kind_truss say "
    "which); mu_snap rows are 'dynamic'; 'pre-snapped' where a model snapped before the "
    "unloading",
    "t_max_rod, t_max_truss": "instant of the maximum of |theta| (rod) and |psi_A| (truss), "
    "from the start of the unloading, in the calibration's time unit (negative for the rod: "
    "during the hold after its pulse)",
    "rod_error": "time-step (step doubling) + mesh (Richardson in the nodes) estimate; "
    "rod_error_is_lower_bound where a part is not estimated (truss.rod.run's errors)",
}


def validity_map(
    cal: Calibration,
    *,
    rates=(0.1, 0.5),
    dalphas=(0.01, 0.1),
    gammas=(0.0, 1.0),
    models=MODELS,
    n_nodes: int = 61,
    dt: float = 0.005,
    mu0: float = 0.35,
    n_phase: int = 3,
) -> dict:
    """Run the like-for-like scenarios and grade each truss rung against the rod.

    Parameters
    ----------
    cal : Calibration
        The calibrated truss (:func:`truss.rod.calibrate`), for the same α and extensibility.
    rates : sequence of float
        |μ̇| per period of the calibration's mode (rod and truss).
    dalphas : sequence of float
        δα̂ (> 0).
    gammas : sequence of float
        Precursor amplitudes γ = θ_osc/δα (≥ 0; 0: no pulse).
    models : sequence of str
        Truss rungs ("linear", "quartic", "exact").
    n_nodes, dt : int, float
        The rod's mesh and its starting time step (units of the paper's t* = 0.108).
    mu0 : float
        Initial end-shortening of both models.
    n_phase : int
        Precursor phases of the rod's envelope.

    Returns
    -------
    dict
        ``rows`` (keys rate, dalpha, gamma, gamma_measured, model, quantity, rod, rod_error,
        rod_error_is_lower_bound, truss, truss_error, mu_of_truss_max, rel_diff, graded_diff,
        grade_scale, grade, kind, kind_rod, kind_truss, t_max_rod, t_max_truss, reason,
        resolved; see ``definitions``), ``skipped`` (scenarios the rod could not run, with the
        reason), ``settings`` (with ``rod_warnings``, the distinct warnings of the rod runs)
        and ``definitions``.
    """
    rates, dalphas, gammas, n_phase, dt = _checked_grid(rates, dalphas, gammas, models, n_phase, dt)
    ts = cal.t_unit.value
    a0 = ArchSpec(alpha=cal.alpha, extensibility=cal.extensibility, n_nodes=n_nodes)
    t_a = antisymmetric_period(a0, mu0, ts)
    rows, skipped = [], []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RodWarning)
        for rate in rates:
            base = {
                "mu0": mu0,
                "rate": rate,
                "t_star": ts,
                "window": "snap",
                "dt": dt * T_STAR / ts,
            }
            for da, gamma in itertools.product(dalphas, gammas):
                arch = dataclasses.replace(a0, dalpha=da)
                try:
                    rod = _rod_side(cal, arch, base, gamma, n_phase, t_a)
                except (RodSolverError, ParameterError) as exc:
                    skipped.append({"rate": rate, "dalpha": da, "gamma": gamma, "reason": str(exc)})
                    continue
                rows += _scenario_rows(cal, rod, rate, gamma, models, mu0)
    rod_warnings = sorted({str(w.message) for w in caught if issubclass(w.category, RodWarning)})
    _warn_once(rod_warnings)
    settings = {
        "alpha": cal.alpha,
        "extensibility": cal.extensibility,
        "n_nodes": n_nodes,
        "dt_t_star_paper": dt,
        "mu0": mu0,
        "n_phase_rod": n_phase,
        "n_phase_truss": TRUSS_PHASES,
        "time_unit_mode": cal.time_unit_mode,
        "rate_unit": f"per period of the {cal.time_unit_mode} mode of the natural state at "
        "mu = 1/4 (rod: t_unit; truss: t_osc of the calibration)",
        "beta": cal.beta.value,
        "l0c": cal.l0c.value,
        "mu_snap_floor": MU_SNAP_FLOOR,
        "rod_warnings": rod_warnings,
    }
    return {"rows": rows, "skipped": skipped, "settings": settings, "definitions": DEFINITIONS}


def _checked_grid(rates, dalphas, gammas, models, n_phase, dt):
    """The validated grid of :func:`validity_map` (ParameterError naming the entry)."""
    rates = [as_positive(f"rates[{i}]", r) for i, r in enumerate(rates)]
    dalphas = [
        as_in_range(f"dalphas[{i}]", d, 0.0, 0.5, lo_open=True) for i, d in enumerate(dalphas)
    ]
    gammas = [as_in_range(f"gammas[{i}]", g, 0.0, 1e3) for i, g in enumerate(gammas)]
    for i, m in enumerate(models):
        if m not in MODELS:
            raise ParameterError(f"models[{i}] must be one of {MODELS} (got {m!r})")
    return rates, dalphas, gammas, as_int_in_range("n_phase", n_phase, 1, 64), as_positive("dt", dt)


def _warn_once(messages: list[str]) -> None:
    """Issue the rod runs' warnings once per kind (mesh, snap past μ = 0), not once per run."""
    snaps = [m for m in messages if m.startswith("the arch snapped at mu")]
    for m in messages:
        if m not in snaps:
            warnings.warn(m, RodWarning, stacklevel=3)
    if snaps:
        warnings.warn(
            f"{len(snaps)} rod run(s) of the map snapped past mu = 0 (listed in "
            f"settings['rod_warnings']), e.g.: {snaps[0]}",
            RodWarning,
            stacklevel=3,
        )


def _rod_kind(rod) -> str:
    """ "static" if the rod's max |θ| lies at the start of its window, else "dynamic"."""
    tol = STATIC_TOLERANCE + 1.5 * rod.protocol.dt
    return "static" if rod.t_theta_max - rod.window[0] <= tol else "dynamic"


def _pre_snapped(rod, tr: dict, mu0: float) -> str:
    """The reason a scenario snapped before the unloading (empty if it did not)."""
    why = []
    if rod.t_snap <= rod.protocol.t_hold + STATIC_TOLERANCE:
        why.append(f"the rod snapped during its precursor pulse and hold (mu_snap = mu0 = {mu0:g})")
    if tr["mu_snap"] is not None and tr["mu_snap"] >= mu0 - STATIC_TOLERANCE:
        why.append(f"the truss snapped before the unloading (mu_snap = mu0 = {mu0:g})")
    return "; ".join(why)


def _scenario_rows(cal, rod, rate, gamma, models, mu0) -> list[dict]:
    """The rows of one scenario (one rod run with errors) for every truss rung."""
    arch = rod.arch
    err, lower = rod.errors["total"], rod.errors["total_is_lower_bound"]
    theta_osc = gamma * arch.delta_alpha  # the precursor (see _rod_side)
    psi0 = theta_osc / (abs(cal.c_at(mu0)) * cal.alpha)
    rod_v = {
        "theta_max": rod.theta_max,
        "amplification": rod.theta_max / theta_osc if gamma > 0 else None,
        "growth": rod.growth,
        "mu_snap": rod.mu_snap,
    }
    rod_e = {**err, "amplification": err["theta_max"] / theta_osc if gamma > 0 else None}
    common = {
        "rate": rate,
        "dalpha": arch.dalpha,
        "gamma": gamma,
        "gamma_measured": rod.theta_osc / arch.delta_alpha if gamma > 0 else 0.0,
        "kind_rod": _rod_kind(rod),
        "t_max_rod": float(rod.t_theta_max - rod.protocol.t_hold),
    }
    rows = []
    for model in models:
        tr = _truss_side(cal, model, rate, arch.dalpha, psi0, mu0)
        th = abs(cal.c_at(tr["mu_m"])) * cal.alpha * tr["max_abs_psi_a"]
        t_rel = math.hypot(tr["cal_rel"], _map_rel_error(cal, tr["mu_m"]))
        truss = {
            "theta_max": th,
            "amplification": th / theta_osc if gamma > 0 else None,
            "growth": th / arch.delta_alpha,
            "mu_snap": tr["mu_snap"],
        }
        kind_truss = "static" if tr["t_max"] <= STATIC_TOLERANCE else "dynamic"
        pre = _pre_snapped(rod, tr, mu0)
        for q in VALIDITY_QUANTITIES:
            rv, tv = rod_v[q], truss[q]
            if rv is None or tv is None:
                continue
            t_err = tr["mu_snap_error"] if q == "mu_snap" else abs(tv) * t_rel
            row = {
                **common,
                "model": model,
                "quantity": q,
                "rod": float(rv),
                "rod_error": rod_e[q],
                "rod_error_is_lower_bound": bool(lower["theta_max" if q == "amplification" else q]),
                "truss": float(tv),
                "truss_error": t_err,
                "mu_of_truss_max": tr["mu_m"],
                "kind_truss": kind_truss,
                "t_max_truss": float(tr["t_max"]),
                "resolved": rod_e[q] is not None and rod_e[q] <= 0.1 * abs(rv),
            }
            rows.append(_graded(row, pre))
    return rows


def _graded(row: dict, pre_snapped: str) -> dict:
    """Add kind, rel_diff, graded_diff, grade_scale, grade and reason to ``row``."""
    rv, tv, q = row["rod"], row["truss"], row["quantity"]
    rel = (tv - rv) / abs(rv) if rv != 0 else None
    scale = max(abs(rv), MU_SNAP_FLOOR) if q == "mu_snap" else abs(rv)
    graded = (tv - rv) / scale if scale != 0 else None
    kinds = (row["kind_rod"], row["kind_truss"])
    if pre_snapped:
        kind, grade_, reason = "pre-snapped", "pre-snapped", pre_snapped
    elif q != "mu_snap" and "static" in kinds:
        who = " and ".join(m for m, k in zip(("rod", "truss"), kinds, strict=True) if k == "static")
        kind, grade_ = "static", "static"
        reason = f"the {who} maximum lies at the start of its window (the initial state's)"
    else:
        kind, grade_, reason = "dynamic", grade(graded), ""
    return {
        **row,
        "rel_diff": rel,
        "graded_diff": graded,
        "grade_scale": scale,
        "grade": grade_,
        "kind": kind,
        "reason": reason,
    }


def grade_table(rows) -> list[dict]:
    """Per (model, quantity): how many graded rows are within 10 %, within 30 %, failed, and how
    many are not graded (static maxima, pre-snapped scenarios)."""
    out = {}
    for r in rows:
        k = (r["model"], r["quantity"])
        d = out.setdefault(
            k,
            {"model": k[0], "quantity": k[1], "10%": 0, "30%": 0, "fail": 0, "not graded": 0},
        )
        d[r["grade"] if r["grade"] in ("10%", "30%", "fail") else "not graded"] += 1
    return list(out.values())


def median_abs_rel_diff(rows, model: str, quantity: str):
    """Median |graded_diff| of the graded rows of one rung and quantity (None if there are none)."""
    v = [
        abs(r["graded_diff"])
        for r in rows
        if r["model"] == model and r["quantity"] == quantity and r["kind"] == "dynamic"
    ]
    return float(np.median(v)) if v else None
