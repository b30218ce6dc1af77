"""Figures, tables and summary of the asymptotics section
(:class:`truss.sections.AsymptoticsStudy`).

Files (prefix ``asymptotics_``): ``solutions.png`` (φ_δα̂, φ_osc, ψ̃ for several γ),
``max_vs_gamma.png`` + ``gamma.csv`` (phase-optimal max ψ̃ vs γ, truss if compared),
``tau_i.png`` + ``tau_i.csv`` (maxima vs τ_i, both conventions), ``local.png`` +
``local.csv`` (truss vs local theory, error of the quadratic approximation of f).
"""

from __future__ import annotations

import math
import pathlib

import numpy as np

from asymptotics import PAPER_VALUES
from truss.sections import AsymptoticsStudy

from ._figures import new_figure, save_figure
from .tables import write_columns

__all__ = ["summary", "write_report_section"]


def write_report_section(study: AsymptoticsStudy, outdir) -> dict:
    """Write the section's files into ``outdir``; return :func:`summary` with their names."""
    outdir = pathlib.Path(outdir)
    files = [
        _solutions_figure(study, outdir / "asymptotics_solutions.png"),
        _tau_i_table(study, outdir / "asymptotics_tau_i.csv"),
        _tau_i_figure(study, outdir / "asymptotics_tau_i.png"),
        _gamma_table(study, outdir / "asymptotics_gamma.csv"),
        _gamma_figure(study, outdir / "asymptotics_max_vs_gamma.png"),
    ]
    if study.local is not None:
        files.append(_local_table(study, outdir / "asymptotics_local.csv"))
        files.append(_local_figure(study, outdir / "asymptotics_local.png"))
    return {**summary(study), "files": files}


def summary(study: AsymptoticsStudy) -> dict:
    """The JSON-able values of the section.

    Raises
    ------
    ArithmeticError
        If a scalar is not finite.
    """
    out = _equation_items(study)
    out.update(_solution_items(study))
    slow, gs = study.tau_i_scan.slow, study.gamma_scan
    out.update(argmax_slow=slow.tau, max_slow=slow.value)
    out.update(
        max_psi=[float(x) for x in gs.maxima["max_psi"]],
        gammas=[float(x) for x in gs.gamma],
        slope_max_psi_vs_gamma=gs.slope,
    )
    if study.local is not None:
        out.update(_local_items(study))
    for k, v in out.items():
        if isinstance(v, float) and not math.isfinite(v):
            raise ArithmeticError(f"asymptotics summary {k} is not finite")
    return out


def _equation_items(study: AsymptoticsStudy) -> dict:
    eq, cr = study.equation, study.critical_rate
    out = {"c": eq.c, "c_source": eq.source, "c_paper": PAPER_VALUES.c}
    out["convention"] = study.convention
    if cr is not None:
        e = cr.experiment
        out.update(protocol=e.protocol, mu0=e.mu0, rate_c=float(cr.rate))
    if eq.kappa is not None:
        out.update(kappa=eq.kappa, time_scale=eq.time_scale)
    return out


def _solution_items(study: AsymptoticsStudy) -> dict:
    s = study.solutions
    return {
        "tau_i_figure": s.tau_i,
        "argmax_phi_da": s.max_phi_da.tau,
        "max_phi_da": s.max_phi_da.value,
        "argmax_phi_osc": s.max_abs_phi_osc.tau,
        "max_abs_phi_osc": s.max_abs_phi_osc.value,
        "envelope_phi_osc_start": s.envelope_start,
        "envelope_phi_osc_at_argmax": s.envelope_at_argmax,
    }


def _local_items(study: AsymptoticsStudy) -> dict:
    q, tr = study.local.quadratic, study.local.trajectory
    near = np.abs(q["tau"]) <= 1.0
    q_error = float(np.max(np.abs(q["error"][near]))) if near.any() else None
    return {
        "tau_i_truss": tr["tau_i"],
        "max_truss_over_dalpha": float(np.max(tr["truss"])),
        "max_local_same_data": float(np.max(tr["local"])),
        "truss_first_peak_tau": tr["truss_first_peak"][0],
        "truss_first_peak": tr["truss_first_peak"][1],
        "tau_snap_truss": tr["tau_snap"],
        "q_at_start": float(q["q_exact"][0]),
        "tau_i_squared": float(q["tau"][0] ** 2),
        "q_error_max_abs_tau_le_1": q_error,
    }


def _solutions_figure(study: AsymptoticsStudy, path: pathlib.Path) -> str:
    s, eq = study.solutions, study.equation
    fig, ax = new_figure((6.4, 4.2))
    ax.plot(s.tau, s.phi_da, "k-", lw=2, label=r"$\phi_{\delta\hat\alpha}$")
    ax.plot(s.tau, s.phi_osc, "--", color="lightcoral", label=r"$\phi_{osc}$")
    for g, psi, m in s.psi:
        ax.plot(s.tau, psi, lw=1, label=rf"$\tilde\psi_A$, $\gamma={g:g}$")
        ax.plot([m.tau], [m.value], "kx")
    env_label = r"envelope of $|\phi_{osc}|$ ($|\tau|>1$)"
    ax.plot(s.envelope_tau, s.envelope, color="lightcoral", lw=0.6, label=env_label)
    ax.plot(s.envelope_tau, -s.envelope, color="lightcoral", lw=0.6)
    ax.plot([s.max_phi_da.tau], [s.max_phi_da.value], "ko")
    ax.plot([s.max_abs_phi_osc.tau], [s.phi_osc_at_argmax], "o", color="lightcoral")
    ax.set_xlabel(r"$\tau$ (critical-equation time)")
    ax.set_ylabel(r"$\tilde\psi_A = \psi_A/\delta\hat\alpha$")
    ax.set_title(rf"$c={eq.c:.4f}$ ({eq.source}), $\tau_i={s.tau_i:.4f}$, {study.convention}")
    ax.legend(fontsize=7)
    return save_figure(fig, path, dpi=120)


def _tau_i_table(study: AsymptoticsStudy, path: pathlib.Path) -> str:
    scan = study.tau_i_scan
    cons, prin = scan.consistent, scan.printed
    columns = {
        "tau_i": scan.tau_i,
        "argmax_phi_da_consistent": cons["argmax_phi_da"],
        "max_phi_da_consistent": cons["max_phi_da"],
        "argmax_phi_da_printed": prin["argmax_phi_da"],
        "max_phi_da_printed": prin["max_phi_da"],
        "argmax_abs_phi_osc": cons["argmax_phi_osc"],
        "max_abs_phi_osc": cons["max_abs_phi_osc"],
    }
    return write_columns(path, columns)


def _tau_i_figure(study: AsymptoticsStudy, path: pathlib.Path) -> str:
    scan = study.tau_i_scan
    tis, cons, prin = scan.tau_i, scan.consistent, scan.printed
    fig, axs = new_figure((9, 3.6), ncols=2)
    axs[0].plot(tis, cons["argmax_phi_da"], "k.-", label=r"$\phi_{\delta\hat\alpha}$ consistent")
    axs[0].plot(tis, prin["argmax_phi_da"], "b.--", label=r"$\phi_{\delta\hat\alpha}$ printed")
    axs[0].plot(tis, cons["argmax_phi_osc"], ".-", color="lightcoral", label=r"$|\phi_{osc}|$")
    axs[0].axhline(scan.slow.tau, color="grey", lw=0.8, label="slow solution")
    axs[0].axhline(PAPER_VALUES.argmax_phi_da, color="k", ls=":", lw=0.8, label="paper 1.41")
    axs[0].axhline(PAPER_VALUES.argmax_phi_osc, color="r", ls=":", lw=0.8, label="paper 1.17")
    axs[0].set_xlabel(r"$\tau_i$")
    axs[0].set_ylabel("argmax τ")
    axs[0].legend(fontsize=6)
    axs[1].plot(tis, cons["max_phi_da"], "k.-", label=r"max $\phi_{\delta\hat\alpha}$ consistent")
    axs[1].plot(tis, prin["max_phi_da"], "b.--", label="printed")
    axs[1].plot(tis, cons["max_abs_phi_osc"], ".-", color="lightcoral", label=r"max $|\phi_{osc}|$")
    axs[1].set_xlabel(r"$\tau_i$")
    axs[1].legend(fontsize=6)
    return save_figure(fig, path, dpi=120)


def _gamma_table(study: AsymptoticsStudy, path: pathlib.Path) -> str:
    gs = study.gamma_scan
    columns = {"gamma": gs.gamma}
    for key in ("tau_i_opt", "max_psi", "argmax_psi", "max_psi_fixed_phase"):
        columns[key] = gs.maxima[key]
    if gs.truss is not None:
        columns["truss_growth"] = gs.truss["truss"]
        columns["local_from_truss_tau_i"] = gs.truss["local"]
    return write_columns(path, columns)


def _gamma_figure(study: AsymptoticsStudy, path: pathlib.Path) -> str:
    gs = study.gamma_scan
    gam, mg, truss = gs.gamma, gs.maxima, gs.truss
    fig, ax = new_figure((5.4, 3.8))
    ax.plot(gam, mg["max_psi"], "k.-", label="critical eq., phase-optimal")
    ax.plot(gam, mg["max_psi_fixed_phase"], "k:", label=rf"fixed $\tau_i={mg['tau_i_fixed']:.3f}$")
    if truss is not None:
        ax.plot(gam, truss["truss"], "o", color="orange", label="truss (linear model)")
        label = rf"critical eq. from truss $\tau_i$ ≈ {truss['tau_i_truss']:.2f}"
        ax.plot(gam, truss["local"], "s", mfc="none", color="grey", label=label)
    ax.set_xlabel(r"$\gamma = \psi_A^0/\delta\hat\alpha$")
    ax.set_ylabel(r"max $\tilde\psi_A$")
    ax.legend(fontsize=7)
    return save_figure(fig, path, dpi=120)


def _local_table(study: AsymptoticsStudy, path: pathlib.Path) -> str:
    q = study.local.quadratic
    columns = {"tau": q["tau"], "q_exact": q["q_exact"], "q_local": q["q_local"]}
    return write_columns(path, columns)


def _local_figure(study: AsymptoticsStudy, path: pathlib.Path) -> str:
    q, tr = study.local.quadratic, study.local.trajectory
    fig, axs = new_figure((9, 3.6), ncols=2)
    axs[0].plot(q["tau"], q["q_exact"], "k-", label=r"$2f/\sqrt{\hat\kappa}$ (truss)")
    axs[0].plot(q["tau"], q["q_local"], "r--", label=r"$\tau^2$ (local)")
    axs[0].set_ylim(-0.5, max(4.0, float(np.nanmax(q["q_exact"][np.abs(q["tau"]) < 2]))))
    axs[0].set_xlabel(r"$\tau$")
    axs[0].legend(fontsize=7)
    axs[1].plot(tr["tau"], tr["truss"], "k-", label=r"truss $\psi_A/\delta\hat\alpha$")
    axs[1].plot(tr["tau"], tr["local"], "r--", lw=1, label="critical eq., truss's data")
    label = r"critical eq., data $c/\tau_i^2$, $2c/\tau_i^3$"
    axs[1].plot(tr["tau"], tr["local_consistent"], "b-", lw=1, label=label)
    if tr["tau_snap"] is not None:
        axs[1].axvline(tr["tau_snap"], color="grey", lw=0.6, label="snap")
    axs[1].set_xlabel(r"$\tau$")
    axs[1].legend(fontsize=7)
    return save_figure(fig, path, dpi=120)
