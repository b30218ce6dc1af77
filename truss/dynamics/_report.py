"""The dynamics section of the main job (``vmtruss run``): statics, critical rate, curves.

Scene table ``[dynamics]`` (every key optional; rates are per ``t_osc``, the paper's unit):

=================  =====================================  =================================
key                meaning                                default
=================  =====================================  =================================
``model_level``    "linear", "quartic"                    "linear"
``protocol``       "rest", "slow-manifold", "ramp"        "slow-manifold"
``mu0``            initial end-shortening (> μ_c)         0.35
``dalpha``         list of imperfections δα̂ (each > 0)    [0.001]
``gamma``          list of γ = ψ_A⁰/δα̂ (each >= 0)        [0.0, 1.0, 10.0]
``rate_min``       smallest rate, per t_osc               0.02
``rate_max``       largest rate, per t_osc                2.0
``n_rates``        number of log-spaced rates             24
``nphase``         phases of the envelope (γ > 0)         8
``window``         "to-snap", "through-snap"              "through-snap"
``method``         "auto", "fast", "reference"            "auto"
``rtol``           integrator relative tolerance          1e-9
``critical_mu0``   μ0 values of the critical-rate scan    [0.3, 0.35, 0.4, 0.5, 0.6, 0.8]
=================  =====================================  =================================
"""

from __future__ import annotations

import csv
import pathlib

import numpy as np

from ..validation import (
    ParameterError,
    as_choice,
    as_in_range,
    as_int_in_range,
)
from ._protocols import PROTOCOLS, WINDOWS, t_stop

__all__ = ["validate_scene_section", "write_report_section", "DEFAULTS"]

DEFAULTS = {
    "model_level": "linear",
    "protocol": "slow-manifold",
    "mu0": 0.35,
    "dalpha": [0.001],
    "gamma": [0.0, 1.0, 10.0],
    "rate_min": 0.02,
    "rate_max": 2.0,
    "n_rates": 24,
    "nphase": 8,
    "window": "through-snap",
    "method": "auto",
    "rtol": 1e-9,
    "critical_mu0": [0.3, 0.35, 0.4, 0.5, 0.6, 0.8],
}


def _as_list(prefix, key, value, check):
    if isinstance(value, int | float) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not value:
        raise ParameterError(f"{prefix}.{key} must be a non-empty list of numbers (got {value!r})")
    if len(value) > 20:
        raise ParameterError(f"{prefix}.{key} must have at most 20 entries (got {len(value)})")
    return [check(f"{prefix}.{key}[{i}]", v) for i, v in enumerate(value)]


def validate_scene_section(table: dict, prefix: str = "dynamics") -> dict:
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
    out = {**DEFAULTS, **table}
    p = prefix
    out["model_level"] = as_choice(f"{p}.model_level", out["model_level"], ("linear", "quartic"))
    out["protocol"] = as_choice(f"{p}.protocol", out["protocol"], PROTOCOLS)
    out["window"] = as_choice(f"{p}.window", out["window"], WINDOWS)
    out["method"] = as_choice(f"{p}.method", out["method"], ("auto", "fast", "reference"))
    out["mu0"] = as_in_range(f"{p}.mu0", out["mu0"], 0.26, 2.0)
    out["dalpha"] = _as_list(
        p, "dalpha", out["dalpha"], lambda n, v: as_in_range(n, v, 0.0, 0.5, lo_open=True)
    )
    out["gamma"] = _as_list(p, "gamma", out["gamma"], lambda n, v: as_in_range(n, v, 0.0, 1000.0))
    out["rate_min"] = as_in_range(f"{p}.rate_min", out["rate_min"], 1e-3, 100.0)
    out["rate_max"] = as_in_range(f"{p}.rate_max", out["rate_max"], 1e-3, 100.0)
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
    return out


def _fast_ok(method: str, model_level: str) -> bool:
    if method == "reference":
        return False
    try:
        from . import _fast

        ok = model_level in _fast.available_models()
    except ParameterError:  # truss._odecore is not built: use the reference path
        ok = False
    if method == "fast" and not ok:
        raise ParameterError("dynamics.method = 'fast' but the compiled fast path is not built")
    return ok


def max_abs_psi_a_grid(rates, phases, *, fast: bool, rtol: float, **kw) -> np.ndarray:
    """``max|ψ_A|`` on the grid rates × phases (rates per ``time_unit``), shape (nr, nph)."""
    from ._simulate import initial_state, simulate

    rates = np.asarray(rates, dtype=float)
    phases = np.asarray(phases, dtype=float)
    if fast:
        from . import _fast
        from ._setup import make_experiment

        R, P = np.meshgrid(rates, phases, indexing="ij")
        y0 = initial_state(R, phase=P, **kw).reshape(-1, 4)
        exp = make_experiment(float(rates[0]), **kw)
        out = _fast.integrate_fast_batch(
            exp.model,
            y0,
            exp.params(exp.mu0),
            mu0=exp.mu0,
            rate_natural=R.ravel() / exp.unit_scale,
            protocol=exp.protocol,
            t_ramp=exp.t_ramp_natural,
            window=exp.window,
            t_osc=exp.t_osc,
            rtol=rtol,
            atol=rtol * 1e-3,
            t_end=np.array(
                [
                    t_stop(exp.mu0, r / exp.unit_scale, exp.protocol, exp.t_ramp_natural)
                    for r in R.ravel()
                ]
            ),
        )
        return np.asarray(out["max_abs_psi_a"]).reshape(R.shape)
    return np.array(
        [
            [
                simulate(r, phase=ph, rtol=rtol, atol=rtol * 1e-3, **kw).max_abs_psi_a
                for ph in phases
            ]
            for r in rates
        ]
    )


def write_report_section(config: dict, outdir: pathlib.Path) -> dict:
    """Write the statics summary, the critical-rate analysis and the amplification curves.

    Files (prefixed ``dynamics_``): ``statics.csv`` (critical points and periods),
    ``branches.png`` (equilibrium branches), ``critical_rate.csv`` (per protocol),
    ``critical_rate_vs_mu0.csv``/``.png`` (r_c and κ vs μ0 per protocol),
    ``amplification.csv`` and ``amplification.png`` (max|ψ_A| vs rate for each δα̂, γ).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import statics
    from ._critical import critical_rate

    outdir = pathlib.Path(outdir)
    model = dict(config.get("model") or {})
    beta = float(model.get("beta", 0.110))
    l0c = float(model.get("l0c", 0.655))
    t_osc = float(model.get("t_osc", 9.477))
    cfg = {k: config.get(k, v) for k, v in DEFAULTS.items()}
    files = []

    # ---- statics
    cp = statics.critical_points(beta=beta, l0c=l0c)
    periods = statics.oscillation_periods(0.25, model="quartic", beta=beta, l0c=l0c, t_osc=t_osc)
    with open(outdir / "dynamics_statics.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["quantity", "value", "unit"])
        w.writerow(["mu_c", cp.mu_c, "dimensionless"])
        w.writerow(["psi_c", cp.psi_c, "dimensionless"])
        w.writerow(["mu_star", cp.mu_star, "dimensionless"])
        w.writerow(["psi_star", cp.psi_star, "dimensionless"])
        w.writerow(["t_osc_computed", cp.t_osc, "natural time (natural state, symmetric, mu=1/4)"])
        for row in periods:
            w.writerow(
                [
                    f"period_{row['state']}_{row['mode']}_mu0.25",
                    row["period_natural"],
                    "natural time",
                ]
            )
    files.append("dynamics_statics.csv")

    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    for da in [0.0, *cfg["dalpha"]]:
        br = statics.branch(
            0.45, mu_min=0.2, mu_max=0.46, dalpha=da, model="quartic", beta=beta, l0c=l0c
        )
        for k in (0, 1):
            ax[k].plot(br.mu, br.q[:, k], lw=1, label=f"δα̂={da:g}")
            for s in br.special:
                ax[k].plot(s.mu, s.q[k], "kx" if s.kind == "fold" else "ko", ms=4)
    ax[0].set(xlabel="μ", ylabel="ψ_S", title="inverted branch (quartic model)")
    ax[1].set(xlabel="μ", ylabel="ψ_A", title="x: fold, o: branch point")
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(outdir / "dynamics_branches.png", dpi=110)
    plt.close(fig)
    files.append("dynamics_branches.png")

    # ---- critical rate per protocol
    crit = {}
    with open(outdir / "dynamics_critical_rate.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "protocol",
                "mu0",
                "rate_c_per_t_osc",
                "rate_c_per_natural_time",
                "kappa_per_t_osc2",
                "kappa_per_natural_time2",
                "c",
                "t_star_t_osc",
                "mu_at_t_star",
            ]
        )
        for prot in PROTOCOLS:
            cr = critical_rate(
                mu0=cfg["mu0"],
                protocol=prot,
                beta=beta,
                l0c=l0c,
                t_osc=t_osc,
                rtol=1e-11,
                atol=1e-13,
                xtol=1e-10,
            )
            crit[prot] = cr
            w.writerow(
                [
                    prot,
                    cr.mu0,
                    cr.rate,
                    cr.rate_natural,
                    cr.kappa_t_osc,
                    cr.kappa_natural,
                    cr.c,
                    cr.t_star,
                    cr.mu_at_t_star,
                ]
            )
    files.append("dynamics_critical_rate.csv")

    # ---- dependence of the critical rate and κ on μ0, per protocol
    mu0s = np.asarray(cfg["critical_mu0"], dtype=float)
    scan_rows = []
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    for prot in PROTOCOLS:
        rc, kc = [], []
        for m0 in mu0s:
            try:
                cr = critical_rate(
                    mu0=float(m0),
                    protocol=prot,
                    beta=beta,
                    l0c=l0c,
                    t_osc=t_osc,
                    rtol=1e-10,
                    atol=1e-12,
                    xtol=1e-9,
                )
                rc.append(cr.rate)
                kc.append(cr.kappa_t_osc)
                scan_rows.append([prot, m0, cr.rate, cr.kappa_t_osc, cr.c])
            except (RuntimeError, ParameterError):  # no critical rate for this start
                rc.append(np.nan)
                kc.append(np.nan)
                scan_rows.append([prot, m0, "", "", ""])
        ax[0].plot(mu0s, rc, marker="o", ms=3, label=prot)
        ax[1].plot(mu0s, kc, marker="o", ms=3, label=prot)
    ax[1].axhline(0.819, color="k", ls=":", lw=1, label="paper κ = 0.819")
    ax[0].set(xlabel="μ0", ylabel="|μ̇|_c (per t_osc)", title="critical rate vs start")
    ax[1].set(xlabel="μ0", ylabel="κ = f''(t*) (per t_osc²)", title="κ vs start")
    ax[0].legend(fontsize=7)
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(outdir / "dynamics_critical_rate_vs_mu0.png", dpi=110)
    plt.close(fig)
    with open(outdir / "dynamics_critical_rate_vs_mu0.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["protocol", "mu0", "rate_c_per_t_osc", "kappa_per_t_osc2", "c"])
        w.writerows(scan_rows)
    files += ["dynamics_critical_rate_vs_mu0.csv", "dynamics_critical_rate_vs_mu0.png"]

    # ---- amplification vs rate
    fast = _fast_ok(cfg["method"], cfg["model_level"])
    rates = np.geomspace(cfg["rate_min"], cfg["rate_max"], cfg["n_rates"])
    rows = []
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for da in cfg["dalpha"]:
        for g in cfg["gamma"]:
            psi_a0 = g * da
            nph = cfg["nphase"] if psi_a0 > 0 else 1
            phases = np.linspace(0, 2 * np.pi, nph, endpoint=False)
            vals = max_abs_psi_a_grid(
                rates,
                phases,
                fast=fast,
                rtol=cfg["rtol"],
                mu0=cfg["mu0"],
                dalpha=da,
                psi_a0=psi_a0,
                protocol=cfg["protocol"],
                model=cfg["model_level"],
                beta=beta,
                l0c=l0c,
                t_osc=t_osc,
                time_unit="t_osc",
                window=cfg["window"],
            )
            env = vals.max(axis=1)
            best = phases[np.argmax(vals, axis=1)]
            for r, e, b in zip(rates, env, best, strict=True):
                rows.append([r, da, g, psi_a0, e, e / da, e / psi_a0 if psi_a0 > 0 else "", b])
            ax.loglog(rates, env / da, marker=".", lw=1, label=f"δα̂={da:g}, γ={g:g}")
    cr = crit[cfg["protocol"]]
    ax.axvline(cr.rate, color="k", ls=":", lw=1, label=f"|μ̇|_c ({cfg['protocol']})")
    ax.set(
        xlabel="|μ̇| (per t_osc)",
        ylabel="G = max|ψ_A| / δα̂ (phase envelope)",
        title=f"{cfg['model_level']} model, {cfg['protocol']} start, μ0={cfg['mu0']:g}",
    )
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(outdir / "dynamics_amplification.png", dpi=110)
    plt.close(fig)
    with open(outdir / "dynamics_amplification.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "rate_per_t_osc",
                "dalpha",
                "gamma",
                "psi_a0",
                "max_abs_psi_a_envelope",
                "growth",
                "amplification",
                "best_phase_rad",
            ]
        )
        w.writerows(rows)
    files += ["dynamics_amplification.csv", "dynamics_amplification.png"]

    return {
        "mu_c": cp.mu_c,
        "mu_star": cp.mu_star,
        "t_osc_computed": cp.t_osc,
        "rate_c_per_t_osc": {p: c.rate for p, c in crit.items()},
        "kappa_per_t_osc2": {p: c.kappa_t_osc for p, c in crit.items()},
        "c": {p: c.c for p, c in crit.items()},
        "curves_method": "fast" if fast else "reference",
        "files": files,
    }
