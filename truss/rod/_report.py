"""The rod section of the main job (``vmtruss run``): the arch experiment and the check.

Scene table ``[rod]`` (every key optional; rates per t* (rod) = per t_osc (truss)):

================  ===============================================  ====================
key               meaning                                          default
================  ===============================================  ====================
``alpha``         clamp angle α (rad), in (0, π/2)                 0.1
``n_nodes``       odd number of rod nodes, in [5, 2001]            61
``dt``            rod time step (t*), in (0, 0.1]                  0.005
``mu0``           initial end-shortening, in (0.2475, 2]           0.35
``rates``         list of |μ̇| for the check (each in (0, 10])      [0.1, 0.25, 0.5, 1.0]
``n_phase``       precursor phases per envelope, in [1, 64]        4
``force``         precursor body force (B/L³) for 𝒜, (0, 1e3]     2.0
``forces``        list of forces for θ_max vs θ_osc                [1.0, 2.0, 4.0]
``dalpha_growth`` list of δα̂ for G against the rate               [0.001, 0.1]
``dalpha_fixed``  δα̂ of θ_max vs θ_osc                             0.001
``rate_fixed``    rate of θ_max vs θ_osc                           0.1
``demo_dalpha``   δα̂ of the θ(t), h(t) figure                      0.1
``demo_rates``    rates of the θ(t), h(t) figure                   [0.1, 0.5, 1.0]
``truss_model``   "linear" or "quartic"                            "linear"
``window``        rod θ_max window: "to-snap", "snap", ...         "snap"
``t_star``        rod time unit of the rates (L²√(ρA/B)), (0, 1]   0.108
================  ===============================================  ====================
"""

from __future__ import annotations

import csv
import math
import pathlib

from ..validation import ParameterError, as_choice, as_in_range, as_int_in_range

__all__ = ["validate_scene_section", "write_report_section", "DEFAULTS"]

DEFAULTS = {
    "alpha": 0.1,
    "n_nodes": 61,
    "dt": 0.005,
    "mu0": 0.35,
    "rates": [0.1, 0.25, 0.5, 1.0],
    "n_phase": 4,
    "force": 2.0,
    "forces": [1.0, 2.0, 4.0],
    "dalpha_growth": [0.001, 0.1],
    "dalpha_fixed": 0.001,
    "rate_fixed": 0.1,
    "demo_dalpha": 0.1,
    "demo_rates": [0.1, 0.5, 1.0],
    "truss_model": "linear",
    "window": "snap",
    "t_star": 0.108,
}

_RANGES = {
    "alpha": (0.0, math.pi / 2, True, True),
    "dt": (0.0, 0.1, True, False),
    "mu0": (0.2475, 2.0, True, False),
    "force": (0.0, 1e3, True, False),
    "dalpha_fixed": (-0.5, 0.5, False, False),
    "rate_fixed": (0.0, 10.0, True, False),
    "demo_dalpha": (-0.5, 0.5, False, False),
    "t_star": (0.0, 1.0, True, False),
}
_LISTS = {
    "rates": (0.0, 10.0, True, False),
    "forces": (0.0, 1e3, True, False),
    "dalpha_growth": (-0.5, 0.5, False, False),
    "demo_rates": (0.0, 10.0, True, False),
}


def validate_scene_section(table: dict, prefix: str) -> dict:
    """Check every key of the ``[rod]`` table and fill the defaults (see the module docstring)."""
    if not isinstance(table, dict):
        raise ParameterError(f"{prefix} must be a table (got {table!r})")
    out = dict(DEFAULTS)
    for key, value in table.items():
        name = f"{prefix}.{key}"
        if key == "enabled":
            continue
        if key not in DEFAULTS:
            raise ParameterError(f"{name} is not a known key (allowed: {', '.join(DEFAULTS)})")
        if key in _RANGES:
            lo, hi, lo_open, hi_open = _RANGES[key]
            out[key] = as_in_range(name, value, lo, hi, lo_open=lo_open, hi_open=hi_open)
        elif key in _LISTS:
            lo, hi, lo_open, hi_open = _LISTS[key]
            if isinstance(value, int | float) and not isinstance(value, bool):
                value = [value]
            if not isinstance(value, list) or not value or len(value) > 50:
                raise ParameterError(
                    f"{name} must be a non-empty list of at most 50 numbers (got {value!r})"
                )
            out[key] = [
                as_in_range(f"{name}[{i}]", v, lo, hi, lo_open=lo_open, hi_open=hi_open)
                for i, v in enumerate(value)
            ]
        elif key == "n_nodes":
            n = as_int_in_range(name, value, 5, 2001)
            if n % 2 == 0:
                raise ParameterError(f"{name} must be an odd integer in [5, 2001] (got {value!r})")
            out[key] = n
        elif key == "n_phase":
            out[key] = as_int_in_range(name, value, 1, 64)
        elif key == "truss_model":
            out[key] = as_choice(name, value, ("linear", "quartic"))
        elif key == "window":
            out[key] = as_choice(name, value, ("to-snap", "snap", "through-snap"))
    if "enabled" in table:
        out["enabled"] = table["enabled"]
    return out


def _write_csv(path, rows):
    if not rows:
        return
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in keys})


def write_report_section(config: dict, outdir: pathlib.Path) -> dict:
    """Run the rod experiments and the truss-versus-rod check; write figures and tables.

    Files (prefix ``rod_``): ``rod_theta_h.png`` (θ(t), h(t) for ``demo_rates``),
    ``rod_check.png`` (𝒜 and G against the rate, rod and truss), ``rod_statics.csv``,
    ``rod_amplification.csv``, ``rod_growth.csv``, ``rod_theta_max_vs_theta_osc.csv``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ._check import check
    from ._model import ArchSpec, Protocol
    from ._run import run

    cfg = validate_scene_section({k: v for k, v in config.items() if k in DEFAULTS}, "rod")
    outdir = pathlib.Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    arch = ArchSpec(alpha=cfg["alpha"], n_nodes=cfg["n_nodes"], dalpha=cfg["demo_dalpha"])
    demos = [run(arch, Protocol(mu0=cfg["mu0"], rate=r, dt=cfg["dt"])) for r in cfg["demo_rates"]]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
    for d in demos:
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
    fig.tight_layout()
    fig.savefig(outdir / "rod_theta_h.png", dpi=120)
    plt.close(fig)

    out = check(
        alpha=cfg["alpha"],
        n_nodes=cfg["n_nodes"],
        dt=cfg["dt"],
        rates=cfg["rates"],
        mu0=cfg["mu0"],
        force=cfg["force"],
        forces=cfg["forces"],
        dalpha_growth=cfg["dalpha_growth"],
        dalpha_fixed=cfg["dalpha_fixed"],
        rate_fixed=cfg["rate_fixed"],
        n_phase=cfg["n_phase"],
        model=cfg["truss_model"],
        t_star=cfg["t_star"],
        window=cfg["window"],
    )
    st = out["statics"]
    _write_csv(outdir / "rod_statics.csv", [{"model": k, **v} for k, v in st.items()])
    _write_csv(outdir / "rod_amplification.csv", out["amplification_vs_rate"])
    _write_csv(
        outdir / "rod_growth.csv",
        [{"dalpha": k, **r} for k, rows in out["growth_vs_rate"].items() for r in rows],
    )
    _write_csv(outdir / "rod_theta_max_vs_theta_osc.csv", out["theta_max_vs_theta_osc"]["rows"])

    fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
    amp = out["amplification_vs_rate"]
    ax[0].loglog(
        [r["rate"] for r in amp],
        [r["rod_amplification"] or float("nan") for r in amp],
        "o-",
        label="rod",
    )
    if out["truss_available"]:
        ax[0].loglog(
            [r["rate"] for r in amp],
            [r.get("truss_amplification") or float("nan") for r in amp],
            "s--",
            label="truss",
        )
    ax[0].set_xlabel("|μ̇| (per t* = per t_osc)")
    ax[0].set_ylabel("A = θ_max/θ_osc (δα̂ = 0)")
    ax[0].legend(fontsize=8)
    for k, rows in out["growth_vs_rate"].items():
        ax[1].loglog(
            [r["rate"] for r in rows], [r["rod_growth"] for r in rows], "o-", label=f"rod δα̂={k}"
        )
        if out["truss_available"]:
            ax[1].loglog(
                [r["rate"] for r in rows],
                [r.get("truss_growth_mapped") or float("nan") for r in rows],
                "s--",
                label=f"truss (×|c|) δα̂={k}",
            )
    ax[1].set_xlabel("|μ̇| (per t* = per t_osc)")
    ax[1].set_ylabel("G = θ_max/δα")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(outdir / "rod_check.png", dpi=120)
    plt.close(fig)
    return {
        "statics": st,
        "mapping_c": out["mapping"]["at_mu0"]["c"],
        "truss_available": out["truss_available"],
        "summary": out["summary"],
        "demo": [d.summary() | {"rate": d.protocol.rate} for d in demos],
        "files": sorted(p.name for p in outdir.glob("rod_*")),
    }
