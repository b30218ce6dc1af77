"""Figures, tables and summary of the rod section (a :class:`truss.sections.RodStudy`).

Files (prefix ``rod_``): ``rod_theta_h.png`` (θ(t), h(t) for ``demo_rates``),
``rod_check.png`` (𝒜 and G against the rate, rod and truss), ``rod_statics.csv``,
``rod_amplification.csv``, ``rod_growth.csv``, ``rod_theta_max_vs_theta_osc.csv``, and the
calibrated comparison: ``rod_calibration.csv`` (β, L0C, time unit with their uncertainties),
``rod_validity.csv`` (the like-for-like rows) and ``rod_validity.png`` (|rel_diff| of each
truss rung against the rate, with the 10 % and 30 % bands).
"""

from __future__ import annotations

import pathlib

from truss.sections import RodStudy

from ._figures import new_figure, save_figure
from .tables import write_records

__all__ = ["calibration_records", "summary", "validity_figure", "write_report_section"]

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
    if "calibration" in out:
        files += [
            write_records(outdir / "rod_calibration.csv", calibration_records(out["calibration"])),
            write_records(outdir / "rod_validity.csv", out["validity"]),
            validity_figure(
                out["validity"], outdir / "rod_validity.png", out["calibration"]["time_unit_mode"]
            ),
        ]
    return {**summary(study), "files": sorted(f for f in files if f is not None)}


def summary(study: RodStudy) -> dict:
    """The JSON-able values of the section: statics, mapping factor, the check's summary and
    the demonstration runs."""
    out = study.check
    res = {
        "statics": out["statics"],
        "mapping_c": out["mapping"]["at_mu0"]["c"],
        "truss_available": out["truss_available"],
        "summary": out["summary"],
        "demo": [d.summary() | {"rate": d.protocol.rate} for d in study.demos],
    }
    if "calibration" in out:
        c = out["calibration"]
        res["calibration"] = {
            k: c[k] for k in ("beta", "beta_error", "l0c", "l0c_error", "time_unit_mode", "t_unit")
        } | {"t_unit_error": c["t_unit_error"], "map_spread": c["map"]["spread"]}
        res["validity_grades"] = out["validity_grades"]
    return res


#: (label, unit, meaning) of the calibration table's rows.
_CAL_ROWS = (
    ("mu_c", "μ_c (rod)", "", "loss of stability of the inverted branch, mesh-extrapolated"),
    ("mu_star", "μ* (rod)", "", "fold of the inverted branch, mesh-extrapolated"),
    ("beta", "β", "", "truss β fitted to the rod's μ_c and μ*"),
    ("l0c", "L0C", "", "truss L0C fitted to the rod's μ_c and μ*"),
    ("t_unit", "t_unit (rod)", "L²√(ρA/B)", "rod period of the time-unit mode at μ = 1/4"),
    ("t_osc", "t_osc (truss)", "natural time", "truss period of the same mode"),
)


def calibration_records(cal: dict) -> list[dict]:
    """The calibration as table rows: quantity, value, error, unit, meaning."""
    rows = []
    for key, label, unit, meaning in _CAL_ROWS:
        v = cal[key]
        if isinstance(v, dict):
            value, err = v["value"], v["error"]
        else:
            value, err = v, cal.get(f"{key}_error")
        rows.append(
            {
                "quantity": label,
                "value": value,
                "error": err,
                "unit": unit,
                "meaning": meaning,
                "time_unit_mode": cal["time_unit_mode"],
            }
        )
    return rows


_MODEL_STYLE = {"linear": ("C0", "o"), "quartic": ("C1", "s"), "exact": ("C2", "^")}
_QUANTITY_LABEL = {
    "theta_max": "θ_max",
    "amplification": "A = θ_max/θ_osc",
    "growth": "G = θ_max/δα",
    "mu_snap": "μ_snap",
}


def validity_figure(rows, path, time_unit_mode: str = "antisymmetric") -> str:
    """|graded_diff| of each truss rung against the rate, one panel per quantity, with the 10 %
    and 30 % bands; marker size grows with γ, filled markers for the smallest δα̂. Only the
    graded rows (``kind == "dynamic"``) are drawn: static maxima and pre-snapped scenarios are
    not graded (:func:`truss.rod.validity_map`)."""
    path = pathlib.Path(path)
    fig, ax = new_figure((12, 3.4), ncols=4)
    dal = sorted({r["dalpha"] for r in rows})
    gam = sorted({r["gamma"] for r in rows})
    for k, q in enumerate(_QUANTITY_LABEL):
        a = ax[k]
        for model, (color, marker) in _MODEL_STYLE.items():
            sel = [
                r
                for r in rows
                if r["quantity"] == q
                and r["model"] == model
                and r.get("kind", "dynamic") == "dynamic"
            ]
            for r in sel:
                size = 4 + 3 * gam.index(r["gamma"])
                face = color if r["dalpha"] == dal[0] else "none"
                a.plot(
                    r["rate"] * (1 + 0.04 * list(_MODEL_STYLE).index(model)),
                    max(abs(r.get("graded_diff", r["rel_diff"])), 1e-4),
                    marker,
                    color=color,
                    mfc=face,
                    ms=size,
                    alpha=0.8,
                )
            a.plot([], [], marker, color=color, label=model)
        a.axhline(0.1, color="k", lw=0.8, ls="--")
        a.axhline(0.3, color="k", lw=0.8, ls=":")
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_xlabel(f"|μ̇| (per {time_unit_mode} period)")
        a.set_title(_QUANTITY_LABEL[q], fontsize=9)
    ax[0].set_ylabel("|truss − rod| / scale")
    ax[0].legend(fontsize=7, title="truss rung", title_fontsize=7)
    fig.suptitle(
        "calibrated truss against the rod, snap-stroke window, dynamic maxima only (dashed "
        f"10 %, dotted 30 %; filled: δα̂ = {dal[0]:g}; larger markers: larger γ; scale |rod|, "
        "for μ_snap max(|rod|, 0.1))",
        fontsize=9,
    )
    return save_figure(fig, path, dpi=120)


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
