"""The asymptotics section of the main job's report (figures, CSV tables, summary)."""

from __future__ import annotations

import csv
import math
import pathlib

import numpy as np

from truss.validation import ParameterError, as_choice, as_in_range, as_int_in_range

from ._constants import PAPER_VALUES

__all__ = ["SCENE_DEFAULTS", "validate_scene_section", "write_report_section"]

#: Keys of the ``[asymptotics]`` scene table and their defaults.
SCENE_DEFAULTS = {
    "c_source": "truss",
    "protocol": "slow-manifold",
    "mu0": 0.35,
    "tau_i": 4.0,
    "gammas": [0.0, 0.25, 0.5, 0.75, 1.0],
    "convention": "consistent",
    "digits": 16,
    "tau_end": 5.0,
    "tau_i_min": 1.5,
    "tau_i_max": 8.0,
    "n_tau_i": 53,
    "compare_truss": True,
    "dalpha": 1e-3,
    "nphase": 8,
}


def validate_scene_section(table: dict, prefix: str) -> dict:
    """Check every key of the ``[asymptotics]`` table and fill defaults.

    Raises :class:`~truss.ParameterError` naming ``prefix.key`` and the allowed range.
    """
    unknown = sorted(set(table) - set(SCENE_DEFAULTS))
    if unknown:
        raise ParameterError(
            f"{prefix}.{unknown[0]} is not a known key (allowed: {', '.join(SCENE_DEFAULTS)})"
        )
    out = {**SCENE_DEFAULTS, **table}
    p = prefix + "."
    out["c_source"] = as_choice(p + "c_source", out["c_source"], ("truss", "paper"))
    out["protocol"] = as_choice(p + "protocol", out["protocol"], ("rest", "slow-manifold", "ramp"))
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
    return out


def _write_csv(path: pathlib.Path, columns: dict) -> None:
    keys = list(columns)
    n = len(np.atleast_1d(columns[keys[0]]))
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for i in range(n):
            w.writerow([f"{float(np.atleast_1d(columns[k])[i]):.12g}" for k in keys])


def write_report_section(config: dict, outdir: pathlib.Path) -> dict:
    """Write the asymptotics figures and tables into ``outdir``; return a JSON-able summary.

    Files (prefix ``asymptotics_``): ``solutions.png`` (φ_δα̂, φ_osc, ψ̃ for several γ),
    ``max_vs_gamma.png`` + ``gamma.csv`` (phase-optimal max ψ̃ vs γ, truss if compared),
    ``tau_i.png`` + ``tau_i.csv`` (maxima vs τ_i, both conventions), ``local.png`` +
    ``local.csv`` (truss vs local theory, error of the quadratic approximation of f).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ._maxima import envelope, temporal_max
    from ._scaling import CriticalEquation
    from ._solution import CriticalSolution
    from ._study import max_psi_vs_gamma, maxima_vs_tau_i

    outdir = pathlib.Path(outdir)
    cfg = {k: v for k, v in config.items() if k != "model"}
    cfg = validate_scene_section(cfg, "asymptotics")
    model = config.get("model", {})
    beta = float(model.get("beta", 0.110))
    l0c = float(model.get("l0c", 0.655))
    t_osc = float(model.get("t_osc", PAPER_VALUES.t_osc))
    cr = None
    if cfg["c_source"] == "truss":
        from truss.dynamics import critical_rate

        cr = critical_rate(
            beta=beta, l0c=l0c, t_osc=t_osc, protocol=cfg["protocol"], mu0=cfg["mu0"]
        )
        eq = CriticalEquation.from_critical_rate(cr)
    else:
        eq = CriticalEquation.paper()
    c = eq.c
    digits, conv, tau_end = cfg["digits"], cfg["convention"], cfg["tau_end"]
    files = []
    summary = {"c": c, "c_source": eq.source, "c_paper": PAPER_VALUES.c, "convention": conv}
    if cr is not None:
        summary.update(protocol=cr.protocol, mu0=cr.mu0, rate_c=float(cr.rate))
    if eq.kappa is not None:
        summary.update(kappa=eq.kappa, time_scale=eq.time_scale)

    # phase-optimal max psi vs gamma (tau_i maximised over one phase period above tau_i)
    gam = np.asarray(cfg["gammas"], dtype=float)
    mg = max_psi_vs_gamma(c, gam, cfg["tau_i"], convention=conv, digits=digits, tau_end=tau_end)

    # 1. solutions at the phase that is optimal for the largest gamma (as in the paper's Fig. 6a)
    ti_fig = float(mg["tau_i_fixed"])
    sol = CriticalSolution(c, ti_fig, convention=conv, digits=digits, basis="real")
    taus = np.linspace(-ti_fig, tau_end, 400)
    phi_da = sol.evaluate(taus, "phi_da")
    phi_osc = sol.evaluate(taus, "phi_osc")
    da = temporal_max(sol, "phi_da", tau_end=tau_end)
    osc = temporal_max(sol, "phi_osc", tau_end=tau_end, absolute=True)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(taus, phi_da, "k-", lw=2, label=r"$\phi_{\delta\hat\alpha}$")
    ax.plot(taus, phi_osc, "--", color="lightcoral", label=r"$\phi_{osc}$")
    for g in cfg["gammas"]:
        if g != 0:
            ax.plot(taus, phi_da + g * phi_osc, lw=1, label=rf"$\tilde\psi_A$, $\gamma={g:g}$")
            m = temporal_max(sol, "psi", gamma=g, tau_end=tau_end)
            ax.plot([m.tau], [m.value], "kx")
    env_t = np.linspace(-ti_fig, tau_end, 200)
    em, ep = envelope(sol, env_t)
    # the incoming/outgoing-wave envelopes are tight only away from the turning point τ = 0
    env = np.where(env_t < -1.0, em, np.where(env_t > 1.0, ep, np.nan))
    ax.plot(
        env_t, env, color="lightcoral", lw=0.6, label=r"envelope of $|\phi_{osc}|$ ($|\tau|>1$)"
    )
    ax.plot(env_t, -env, color="lightcoral", lw=0.6)
    ax.plot([da.tau], [da.value], "ko")
    ax.plot([osc.tau], [float(sol.phi_osc(osc.tau))], "o", color="lightcoral")
    ax.set_xlabel(r"$\tau$ (critical-equation time)")
    ax.set_ylabel(r"$\tilde\psi_A = \psi_A/\delta\hat\alpha$")
    ax.set_title(rf"$c={c:.4f}$ ({eq.source}), $\tau_i={ti_fig:.4f}$, {conv}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(outdir / "asymptotics_solutions.png", dpi=120)
    plt.close(fig)
    files.append("asymptotics_solutions.png")
    env_at = envelope(sol, [osc.tau])
    summary.update(
        tau_i_figure=ti_fig,
        argmax_phi_da=da.tau,
        max_phi_da=da.value,
        argmax_phi_osc=osc.tau,
        max_abs_phi_osc=osc.value,
        envelope_phi_osc_start=float(em[0]),
        envelope_phi_osc_at_argmax=float((env_at[1] if osc.tau >= 0 else env_at[0])[0]),
    )

    # 2. tau_i dependence, both conventions
    tis = np.linspace(cfg["tau_i_min"], cfg["tau_i_max"], cfg["n_tau_i"])
    cons = maxima_vs_tau_i(c, tis, convention="consistent", digits=digits, tau_end=tau_end)
    prin = maxima_vs_tau_i(c, tis, convention="printed", digits=digits, tau_end=tau_end)
    slow = CriticalSolution(c, cfg["tau_i_max"], convention="slow", digits=digits)
    slow_max = temporal_max(slow, "phi_da", tau_end=tau_end)
    _write_csv(
        outdir / "asymptotics_tau_i.csv",
        {
            "tau_i": tis,
            "argmax_phi_da_consistent": cons["argmax_phi_da"],
            "max_phi_da_consistent": cons["max_phi_da"],
            "argmax_phi_da_printed": prin["argmax_phi_da"],
            "max_phi_da_printed": prin["max_phi_da"],
            "argmax_abs_phi_osc": cons["argmax_phi_osc"],
            "max_abs_phi_osc": cons["max_abs_phi_osc"],
        },
    )
    files.append("asymptotics_tau_i.csv")
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.6))
    axs[0].plot(tis, cons["argmax_phi_da"], "k.-", label=r"$\phi_{\delta\hat\alpha}$ consistent")
    axs[0].plot(tis, prin["argmax_phi_da"], "b.--", label=r"$\phi_{\delta\hat\alpha}$ printed")
    axs[0].plot(tis, cons["argmax_phi_osc"], ".-", color="lightcoral", label=r"$|\phi_{osc}|$")
    axs[0].axhline(slow_max.tau, color="grey", lw=0.8, label="slow solution")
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
    fig.tight_layout()
    fig.savefig(outdir / "asymptotics_tau_i.png", dpi=120)
    plt.close(fig)
    files.append("asymptotics_tau_i.png")
    summary.update(argmax_slow=slow_max.tau, max_slow=slow_max.value)

    # 3. max psi vs gamma (phase-optimal), with the truss if asked
    cols = {
        "gamma": gam,
        "tau_i_opt": mg["tau_i_opt"],
        "max_psi": mg["max_psi"],
        "argmax_psi": mg["argmax_psi"],
        "max_psi_fixed_phase": mg["max_psi_fixed_phase"],
    }
    truss_cmp = None
    if cfg["compare_truss"] and cr is not None:
        from ._compare import compare_trajectory, growth_vs_gamma, quadratic_f_error

        truss_cmp = growth_vs_gamma(
            cr,
            gam,
            dalpha=cfg["dalpha"],
            beta=beta,
            l0c=l0c,
            nphase=cfg["nphase"],
            digits=digits,
            tau_end=tau_end,
        )
        cols["truss_growth"] = truss_cmp["truss"]
        cols["local_from_truss_tau_i"] = truss_cmp["local"]
    _write_csv(outdir / "asymptotics_gamma.csv", cols)
    files.append("asymptotics_gamma.csv")
    fig, ax = plt.subplots(figsize=(5.4, 3.8))
    ax.plot(gam, mg["max_psi"], "k.-", label="critical eq., phase-optimal")
    ax.plot(gam, mg["max_psi_fixed_phase"], "k:", label=rf"fixed $\tau_i={mg['tau_i_fixed']:.3f}$")
    if truss_cmp is not None:
        ax.plot(gam, truss_cmp["truss"], "o", color="orange", label="truss (linear model)")
        ax.plot(
            gam,
            truss_cmp["local"],
            "s",
            mfc="none",
            color="grey",
            label=rf"critical eq. from truss $\tau_i$ ≈ {truss_cmp['tau_i_truss']:.2f}",
        )
    ax.set_xlabel(r"$\gamma = \psi_A^0/\delta\hat\alpha$")
    ax.set_ylabel(r"max $\tilde\psi_A$")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(outdir / "asymptotics_max_vs_gamma.png", dpi=120)
    plt.close(fig)
    files.append("asymptotics_max_vs_gamma.png")
    slope = np.polyfit(gam, mg["max_psi"], 1)[0] if len(gam) > 1 else None
    summary.update(
        max_psi=[float(x) for x in mg["max_psi"]],
        gammas=[float(x) for x in gam],
        slope_max_psi_vs_gamma=None if slope is None else float(slope),
    )

    # 4. local theory against the truss
    if cfg["compare_truss"] and cr is not None:
        q = quadratic_f_error(cr, beta=beta, l0c=l0c)
        tr = compare_trajectory(cr, dalpha=cfg["dalpha"], beta=beta, l0c=l0c, digits=digits)
        _write_csv(
            outdir / "asymptotics_local.csv",
            {"tau": q["tau"], "q_exact": q["q_exact"], "q_local": q["q_local"]},
        )
        files.append("asymptotics_local.csv")
        fig, axs = plt.subplots(1, 2, figsize=(9, 3.6))
        axs[0].plot(q["tau"], q["q_exact"], "k-", label=r"$2f/\sqrt{\hat\kappa}$ (truss)")
        axs[0].plot(q["tau"], q["q_local"], "r--", label=r"$\tau^2$ (local)")
        axs[0].set_ylim(-0.5, max(4.0, float(np.nanmax(q["q_exact"][np.abs(q["tau"]) < 2]))))
        axs[0].set_xlabel(r"$\tau$")
        axs[0].legend(fontsize=7)
        axs[1].plot(tr["tau"], tr["truss"], "k-", label=r"truss $\psi_A/\delta\hat\alpha$")
        axs[1].plot(tr["tau"], tr["local"], "r--", lw=1, label="critical eq., truss's data")
        axs[1].plot(
            tr["tau"],
            tr["local_consistent"],
            "b-",
            lw=1,
            label=r"critical eq., data $c/\tau_i^2$, $2c/\tau_i^3$",
        )
        if tr["tau_snap"] is not None:
            axs[1].axvline(tr["tau_snap"], color="grey", lw=0.6, label="snap")
        axs[1].set_xlabel(r"$\tau$")
        axs[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(outdir / "asymptotics_local.png", dpi=120)
        plt.close(fig)
        files.append("asymptotics_local.png")
        near = np.abs(q["tau"]) <= 1.0
        summary.update(
            tau_i_truss=tr["tau_i"],
            max_truss_over_dalpha=float(np.max(tr["truss"])),
            max_local_same_data=float(np.max(tr["local"])),
            truss_first_peak_tau=tr["truss_first_peak"][0],
            truss_first_peak=tr["truss_first_peak"][1],
            tau_snap_truss=tr["tau_snap"],
            q_at_start=float(q["q_exact"][0]),
            tau_i_squared=float(q["tau"][0] ** 2),
            q_error_max_abs_tau_le_1=float(np.max(np.abs(q["error"][near])))
            if near.any()
            else None,
        )
    for k, v in summary.items():
        if isinstance(v, float) and not math.isfinite(v):
            raise ArithmeticError(f"asymptotics summary {k} is not finite")
    summary["files"] = files
    return summary
