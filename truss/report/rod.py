"""Figures, tables and summary of the rod section (a :class:`truss.rod.RodStudy`).

Files (prefix ``rod_``): ``rod_theta_h.png`` (θ(t), h(t) for ``demo_rates``),
``rod_check.png`` (𝒜 and G against the rate, rod and truss), ``rod_statics.csv``,
``rod_amplification.csv``, ``rod_growth.csv``, ``rod_theta_max_vs_theta_osc.csv``.
"""

from __future__ import annotations

import pathlib

from truss.rod import RodStudy

from ._figures import new_figure, save_figure
from .tables import write_records

__all__ = ["summary", "write_report_section"]

_NAN = float("nan")


def write_report_section(study: RodStudy, outdir) -> dict:
    """Write the section's files into ``outdir``; return :func:`summary` with their names
    (sorted; a table without rows is not written)."""
    outdir = pathlib.Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    out = study.check
    files = [
        _demo_figure(study, outdir / "rod_theta_h.png"),
        write_records(
            outdir / "rod_statics.csv", [{"model": k, **v} for k, v in out["statics"].items()]
        ),
        write_records(outdir / "rod_amplification.csv", out["amplification_vs_rate"]),
        write_records(
            outdir / "rod_growth.csv",
            [{"dalpha": k, **r} for k, rows in out["growth_vs_rate"].items() for r in rows],
        ),
        write_records(
            outdir / "rod_theta_max_vs_theta_osc.csv", out["theta_max_vs_theta_osc"]["rows"]
        ),
        _check_figure(study, outdir / "rod_check.png"),
    ]
    return {**summary(study), "files": sorted(f for f in files if f is not None)}


def summary(study: RodStudy) -> dict:
    """The JSON-able values of the section: statics, mapping factor, the check's summary and
    the demonstration runs."""
    out = study.check
    return {
        "statics": out["statics"],
        "mapping_c": out["mapping"]["at_mu0"]["c"],
        "truss_available": out["truss_available"],
        "summary": out["summary"],
        "demo": [d.summary() | {"rate": d.protocol.rate} for d in study.demos],
    }


def _demo_figure(study: RodStudy, path: pathlib.Path) -> str:
    arch = study.arch
    fig, ax = new_figure((9, 3.4), ncols=2)
    for d in study.demos:
        ax[0].plot(d.mu, d.theta, label=f"|μ̇| = {d.protocol.rate:g}")
        ax[1].plot(d.mu, d.h / arch.alpha)
    ax[0].set_xlabel("μ")
    ax[0].set_ylabel("θ (rad)")
    ax[1].set_xlabel("μ")
    ax[1].set_ylabel("h / (αL)")
    ax[0].invert_xaxis()
    ax[1].invert_xaxis()
    ax[0].legend(fontsize=8)
    fig.suptitle(f"rod: α = {arch.alpha:g}, δα̂ = {arch.dalpha:g}, no precursor pulse")
    return save_figure(fig, path, dpi=120)


def _check_figure(study: RodStudy, path: pathlib.Path) -> str:
    out = study.check
    fig, ax = new_figure((9, 3.4), ncols=2)
    amp = out["amplification_vs_rate"]
    rates = [r["rate"] for r in amp]
    ax[0].loglog(rates, [r["rod_amplification"] or _NAN for r in amp], "o-", label="rod")
    if out["truss_available"]:
        truss = [r.get("truss_amplification") or _NAN for r in amp]
        ax[0].loglog(rates, truss, "s--", label="truss")
    ax[0].set_xlabel("|μ̇| (per t* = per t_osc)")
    ax[0].set_ylabel("A = θ_max/θ_osc (δα̂ = 0)")
    ax[0].legend(fontsize=8)
    for k, rows in out["growth_vs_rate"].items():
        rates = [r["rate"] for r in rows]
        ax[1].loglog(rates, [r["rod_growth"] for r in rows], "o-", label=f"rod δα̂={k}")
        if out["truss_available"]:
            truss = [r.get("truss_growth_mapped") or _NAN for r in rows]
            ax[1].loglog(rates, truss, "s--", label=f"truss (×|c|) δα̂={k}")
    ax[1].set_xlabel("|μ̇| (per t* = per t_osc)")
    ax[1].set_ylabel("G = θ_max/δα")
    ax[1].legend(fontsize=7)
    return save_figure(fig, path, dpi=120)
