"""Parameter studies of the critical equation: τ_i dependence of the maxima, max ψ̃ against γ."""

from __future__ import annotations

import numpy as np

from ._maxima import phase_optimal_max, solution, temporal_max

__all__ = ["maxima_vs_tau_i", "max_psi_vs_gamma"]


def maxima_vs_tau_i(
    c,
    tau_is,
    *,
    convention="consistent",
    digits=16,
    tau_end=5.0,
    basis="real",
    method="closed-form",
) -> dict:
    """Temporal maxima of φ_δα̂ (signed) and |φ_osc| for each start time τ_i.

    Returns a dict of float64 arrays: ``tau_i``, ``argmax_phi_da``, ``max_phi_da``,
    ``argmax_phi_osc``, ``max_abs_phi_osc`` (maxima on [−τ_i, tau_end], refined on the
    solution of ``method``: the closed form at ``digits`` — ``basis="real"`` by default,
    equivalent to the D basis and ~5x faster — or the float64 solution).
    """
    tau_is = np.asarray(tau_is, dtype=float)
    keys = ("argmax_phi_da", "max_phi_da", "argmax_phi_osc", "max_abs_phi_osc")
    out = {k: np.empty_like(tau_is) for k in keys}
    for k, ti in enumerate(tau_is):
        s = solution(c, ti, convention=convention, digits=digits, basis=basis, method=method)
        da = temporal_max(s, "phi_da", tau_end=tau_end, errors=False)
        osc = temporal_max(s, "phi_osc", tau_end=tau_end, absolute=True, errors=False)
        out["argmax_phi_da"][k], out["max_phi_da"][k] = da.tau, da.value
        out["argmax_phi_osc"][k], out["max_abs_phi_osc"][k] = osc.tau, osc.value
    return {"tau_i": tau_is, **out}


def max_psi_vs_gamma(
    c,
    gammas,
    tau_i_lo,
    *,
    convention="consistent",
    digits=16,
    tau_end=5.0,
    nscan=32,
    basis="real",
    method="closed-form",
) -> dict:
    """Phase-optimal max ψ̃ for each γ (τ_i maximised over one phase period above tau_i_lo).

    Also returns the fixed-phase value at the phase that is optimal for the largest γ, to show
    the linearity in γ at fixed τ_i. Float64 arrays ``gamma``, ``tau_i_opt``, ``max_psi``,
    ``argmax_psi``, ``max_psi_fixed_phase``.
    """
    gammas = np.asarray(gammas, dtype=float)
    out = {k: np.empty_like(gammas) for k in ("tau_i_opt", "max_psi", "argmax_psi")}
    for k, g in enumerate(gammas):
        ti, ext = phase_optimal_max(
            c,
            g,
            tau_i_lo,
            convention=convention,
            digits=digits,
            tau_end=tau_end,
            nscan=nscan,
            basis=basis,
            method=method,
        )
        out["tau_i_opt"][k], out["max_psi"][k], out["argmax_psi"][k] = ti, ext.value, ext.tau
    ti_ref = float(out["tau_i_opt"][int(np.argmax(np.abs(gammas)))])
    s = solution(c, ti_ref, convention=convention, digits=digits, basis=basis, method=method)
    fixed = np.array(
        [temporal_max(s, "psi", gamma=g, tau_end=tau_end, errors=False).value for g in gammas]
    )
    return {"gamma": gammas, **out, "max_psi_fixed_phase": fixed, "tau_i_fixed": ti_ref}
