"""The critical equation against the truss (reduced "linear" model) at the critical rate.

Two comparisons, both from D1's :func:`truss.dynamics.critical_rate` and
:func:`truss.dynamics.simulate` (nothing is hard-coded):

* :func:`quadratic_f_error`: along the critical trajectory, the exact coefficient of ψ̃ in the
  τ-equation, Q(τ) = 2f(t)/√κ̂ (natural time, τ = κ̂^{1/4}(t̂ − t̂*)), against the local
  approximation τ². This is the only approximation of the critical equation besides ψ_A ≪ 1.
* :func:`compare_trajectory`: ψ_A(t)/δα̂ of the truss against ψ̃(τ(t)) of the critical equation
  started at τ0 = −κ̂^{1/4} t̂* from the truss's own initial data (the difference is then due to
  the local approximation of f only) and from the paper's consistent data c/τ_i², 2c/τ_i³.
* :func:`growth_vs_gamma`: max|ψ_A|/δα̂ against γ, phase-maximised on both sides (precursor
  phase for the truss, τ_i for the critical equation) — the paper's Fig. 6b.
"""

from __future__ import annotations

import math

import numpy as np

from truss.codegen import coefficient_values
from truss.constants import BETA, L0C
from truss.dynamics import phase_envelope, simulate

from ._float64 import Float64Solution
from ._maxima import phase_optimal_max
from ._scaling import CriticalEquation
from ._solution import CriticalSolution

__all__ = ["quadratic_f_error", "compare_trajectory", "growth_vs_gamma", "natural_scale"]


def natural_scale(cr) -> tuple[float, float]:
    """(s, t̂*): τ = s (t̂ − t̂*) with s = κ̂^{1/4} (natural time)."""
    s = float(cr.kappa_natural) ** 0.25
    return s, float(cr.t_star) * cr.experiment.unit_scale


def _coefficients(beta, l0c):
    return coefficient_values(beta, l0c)


def quadratic_f_error(cr, *, beta=BETA, l0c=L0C, n=801) -> dict:
    """Q(τ) = 2f/√κ̂ along the critical trajectory against τ² (arrays; τ over the trajectory)."""
    traj = cr.trajectory
    s, ts = natural_scale(cr)
    t = np.linspace(float(traj.ts[0]), float(traj.t_snap), n)
    z = traj.reduced(t)
    coef = _coefficients(beta, l0c)
    f = coef["b1"] - coef["b2"] * traj.mu(t) + coef["b3"] * z[0] ** 2
    tau = s * (t - ts)
    q = 2 * f / math.sqrt(float(cr.kappa_natural))
    return {"tau": tau, "q_exact": q, "q_local": tau**2, "error": q - tau**2}


def compare_trajectory(
    cr,
    *,
    gamma=0.0,
    dalpha=1e-3,
    phase=0.0,
    beta=BETA,
    l0c=L0C,
    digits=16,
    n=600,
    method="closed-form",
) -> dict:
    """ψ_A/δα̂ of the truss against the critical equation with the truss's initial data (the
    equation solved by ``method``: the closed form at ``digits``, or float64)."""
    eq = CriticalEquation.from_critical_rate(cr)
    s, ts = natural_scale(cr)
    e = cr.experiment
    res = simulate(
        cr.rate,
        mu0=e.mu0,
        dalpha=dalpha,
        psi_a0=gamma * dalpha,
        phase=phase,
        protocol=e.protocol,
        model=e.model,
        beta=beta,
        l0c=l0c,
        t_osc=e.t_osc,
        time_unit=e.time_unit,
        window="through-snap",
    )
    traj = res.trajectory
    t_end = float(res.window[1]) * e.unit_scale
    t = np.linspace(0.0, t_end, n)
    z = traj.reduced(t)
    tau = s * (t - ts)
    tau_i = -float(tau[0])
    # d/dτ = (1/s) d/dt̂
    y0 = float(z[1][0]) / dalpha
    dy0 = float(z[3][0]) / (dalpha * s)
    if method == "float64":
        sol = Float64Solution(eq.c, tau_i, initial=(y0, dy0))
        cons = Float64Solution(eq.c, tau_i, convention="consistent")
    else:
        sol = CriticalSolution(eq.c, tau_i, digits=digits, initial=(y0, dy0), basis="real")
        cons = CriticalSolution(eq.c, tau_i, digits=digits, convention="consistent", basis="real")
    local = sol.evaluate(tau, "phi_da")
    local_cons = cons.evaluate(tau, "phi_da")
    truss = z[1] / dalpha
    # first local maximum of the truss response after the start (the pre-/at-snap peak)
    dz = np.diff(truss)
    k = int(np.argmax((dz[:-1] > 0) & (dz[1:] <= 0))) + 1
    return {
        "tau": tau,
        "truss": truss,
        "local": local,
        "local_consistent": local_cons,
        "tau_i": tau_i,
        "initial": (y0, dy0),
        "c": eq.c,
        "truss_first_peak": (float(tau[k]), float(truss[k])),
        "tau_snap": None
        if res.t_snap_natural is None
        else float(s * (float(res.t_snap_natural) - ts)),
    }


def growth_vs_gamma(
    cr,
    gammas,
    *,
    dalpha=1e-3,
    beta=BETA,
    l0c=L0C,
    nphase=12,
    digits=16,
    tau_end=None,
    method="closed-form",
) -> dict:
    """Phase-maximised max|ψ_A|/δα̂ of the truss (on the compiled fast path) and max ψ̃ of the
    critical equation vs γ (by ``method``: the closed form at ``digits``, or float64)."""
    eq = CriticalEquation.from_critical_rate(cr)
    s, ts = natural_scale(cr)
    tau_i = s * ts
    gammas = np.asarray(gammas, dtype=float)
    truss_vals = np.empty_like(gammas)
    local_vals = np.empty_like(gammas)
    tau_opt = np.empty_like(gammas)
    e = cr.experiment
    kw = dict(
        mu0=e.mu0,
        dalpha=dalpha,
        protocol=e.protocol,
        model=e.model,
        beta=beta,
        l0c=l0c,
        t_osc=e.t_osc,
        time_unit=e.time_unit,
        window="through-snap",
        method="fast",  # the compiled core: the same steps as SciPy's DOP853
    )
    for k, g in enumerate(gammas):
        if g == 0:
            truss_vals[k] = abs(simulate(cr.rate, psi_a0=0.0, **kw).max_abs_psi_a) / dalpha
        else:
            env = phase_envelope(cr.rate, nphase=nphase, psi_a0=g * dalpha, **kw)
            truss_vals[k] = float(env.envelope) / dalpha
        end = tau_end if tau_end is not None else 5.0
        ti, ext = phase_optimal_max(
            eq.c, g, tau_i, digits=digits, tau_end=end, basis="real", method=method
        )
        local_vals[k], tau_opt[k] = ext.value, ti
    return {
        "gamma": gammas,
        "truss": truss_vals,
        "local": local_vals,
        "tau_i_opt": tau_opt,
        "tau_i_truss": tau_i,
    }
