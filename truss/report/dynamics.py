"""Figures, tables and summary of the dynamics section (a :class:`truss.sections.DynamicsStudy`).

Files (prefixed ``dynamics_``): ``statics.csv`` (critical points and periods),
``branches.png`` (equilibrium branches), ``critical_rate.csv`` (per protocol),
``critical_rate_vs_mu0.csv``/``.png`` (r_c and κ vs μ0 per protocol),
``amplification.csv`` and ``amplification.png`` (max|ψ_A| vs rate for each δα̂, γ).
"""

from __future__ import annotations

import pathlib

import numpy as np

from truss.sections import DynamicsStudy

from ._figures import new_figure, save_figure
from .tables import write_rows

__all__ = ["summary", "write_report_section"]


def write_report_section(study: DynamicsStudy, outdir) -> dict:
    """Write the section's files into ``outdir``; return :func:`summary` with their names."""
    outdir = pathlib.Path(outdir)
    files = [
        _statics_table(study, outdir / "dynamics_statics.csv"),
        _branches_figure(study, outdir / "dynamics_branches.png"),
    ]
    if study.critical:  # the scene asked for the critical rate
        files += [
            _critical_table(study, outdir / "dynamics_critical_rate.csv"),
            _scan_table(study, outdir / "dynamics_critical_rate_vs_mu0.csv"),
            _scan_figure(study, outdir / "dynamics_critical_rate_vs_mu0.png"),
        ]
    if study.curves:  # the scene asked for the amplification curves
        files += [
            _amplification_table(study, outdir / "dynamics_amplification.csv"),
            _amplification_figure(study, outdir / "dynamics_amplification.png"),
        ]
    return {**summary(study), "files": files}


def summary(study: DynamicsStudy) -> dict:
    """The JSON-able scalars of the section (rates per t_osc, κ per t_osc²)."""
    cp, crit = study.critical_points, study.critical
    return {
        "mu_c": cp.mu_c,
        "mu_star": cp.mu_star,
        "t_osc_computed": cp.t_osc,
        "rate_c_per_t_osc": {p: c.rate for p, c in crit.items()},
        "kappa_per_t_osc2": {p: c.kappa_t_osc for p, c in crit.items()},
        "c": {p: c.c for p, c in crit.items()},
        "curves_method": study.curves_method,
    }


def _statics_table(study: DynamicsStudy, path: pathlib.Path) -> str:
    cp = study.critical_points
    rows = [
        ["mu_c", cp.mu_c, "dimensionless"],
        ["psi_c", cp.psi_c, "dimensionless"],
        ["mu_star", cp.mu_star, "dimensionless"],
        ["psi_star", cp.psi_star, "dimensionless"],
        ["t_osc_computed", cp.t_osc, "natural time (natural state, symmetric, mu=1/4)"],
    ]
    for row in study.periods:
        name = f"period_{row['state']}_{row['mode']}_mu0.25"
        rows.append([name, row["period_natural"], "natural time"])
    return write_rows(path, ["quantity", "value", "unit"], rows)


def _branches_figure(study: DynamicsStudy, path: pathlib.Path) -> str:
    fig, ax = new_figure((9, 3.6), ncols=2)
    for da, br in study.branches:
        for k in (0, 1):
            ax[k].plot(br.mu, br.q[:, k], lw=1, label=f"δα̂={da:g}")
            for s in br.special:
                ax[k].plot(s.mu, s.q[k], "kx" if s.kind == "fold" else "ko", ms=4)
    ax[0].set(xlabel="μ", ylabel="ψ_S", title="inverted branch (quartic model)")
    ax[1].set(xlabel="μ", ylabel="ψ_A", title="x: fold, o: branch point")
    if study.branches:
        ax[0].legend(fontsize=7)
    return save_figure(fig, path, dpi=110)


def _critical_table(study: DynamicsStudy, path: pathlib.Path) -> str:
    header = [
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
    rows = [
        [p, cr.experiment.mu0, cr.rate, cr.rate_natural, cr.kappa_t_osc, cr.kappa_natural]
        + [cr.c, cr.t_star, cr.mu_at_t_star]
        for p, cr in study.critical.items()
    ]
    return write_rows(path, header, rows)


def _scan_table(study: DynamicsStudy, path: pathlib.Path) -> str:
    rows = []
    for scan in study.scans:
        for m0, r, k, c in zip(scan.mu0, scan.rate, scan.kappa_t_osc, scan.c, strict=True):
            found = not np.isnan(r)
            rows.append([scan.protocol, m0, *((r, k, c) if found else ("", "", ""))])
    header = ["protocol", "mu0", "rate_c_per_t_osc", "kappa_per_t_osc2", "c"]
    return write_rows(path, header, rows)


def _scan_figure(study: DynamicsStudy, path: pathlib.Path) -> str:
    fig, ax = new_figure((9, 3.6), ncols=2)
    for scan in study.scans:
        ax[0].plot(scan.mu0, scan.rate, marker="o", ms=3, label=scan.protocol)
        ax[1].plot(scan.mu0, scan.kappa_t_osc, marker="o", ms=3, label=scan.protocol)
    ax[1].axhline(0.819, color="k", ls=":", lw=1, label="paper κ = 0.819")
    ax[0].set(xlabel="μ0", ylabel="|μ̇|_c (per t_osc)", title="critical rate vs start")
    ax[1].set(xlabel="μ0", ylabel="κ = f''(t*) (per t_osc²)", title="κ vs start")
    ax[0].legend(fontsize=7)
    ax[1].legend(fontsize=7)
    return save_figure(fig, path, dpi=110)


def _amplification_table(study: DynamicsStudy, path: pathlib.Path) -> str:
    rows = []
    for cv in study.curves:
        da, g, a0 = cv.dalpha, cv.gamma, cv.psi_a0
        for r, e, b in zip(study.rates, cv.envelope, cv.best_phase, strict=True):
            rows.append([r, da, g, a0, e, e / da, e / a0 if a0 > 0 else "", b])
    header = [
        "rate_per_t_osc",
        "dalpha",
        "gamma",
        "psi_a0",
        "max_abs_psi_a_envelope",
        "growth",
        "amplification",
        "best_phase_rad",
    ]
    return write_rows(path, header, rows)


def _amplification_figure(study: DynamicsStudy, path: pathlib.Path) -> str:
    fig, ax = new_figure((5.5, 4))
    for cv in study.curves:
        label = f"δα̂={cv.dalpha:g}, γ={cv.gamma:g}"
        ax.loglog(study.rates, cv.envelope / cv.dalpha, marker=".", lw=1, label=label)
    if study.protocol in study.critical:
        rate_c = study.critical[study.protocol].rate
        ax.axvline(rate_c, color="k", ls=":", lw=1, label=f"|μ̇|_c ({study.protocol})")
    ax.set(
        xlabel="|μ̇| (per t_osc)",
        ylabel="G = max|ψ_A| / δα̂ (phase envelope)",
        title=f"{study.model_level} model, {study.protocol} start, μ0={study.mu0:g}",
    )
    ax.legend(fontsize=7)
    return save_figure(fig, path, dpi=110)
