"""
Fig. 6b–c: the maximum asymmetry against γ and against the start τ_i
=====================================================================

**The paper** (Fig. 6b) plots the maximum of ψ̃ = φ_δα̂ + γ φ_osc of the critical equation
ψ̃'' = c − τ²ψ̃ against γ = ψ_A⁰/δα̂, with the phase chosen so that the maximum is largest,
against the full truss equations (dyn1B, dyn2B) at δα̂ = 0.001: "well approximated by a line
with positive gradient". (Fig. 6c) at γ > 0 the start τ_i sets the phase of the oscillation and
strongly changes the maximum.

**The toolkit** solves the critical equation in closed form (:func:`asymptotics.max_psi_vs_gamma`:
τ_i maximised over one phase period above 3; :func:`asymptotics.maxima_vs_tau_i`, the
``"consistent"`` initial data ψ̃(−τ_i) = c/τ_i², ψ̃'(−τ_i) = 2c/τ_i³), with c from the truss's
adiabatic critical trajectory (:meth:`asymptotics.CriticalEquation.from_truss`). The truss side
is the linear model at its critical rate (:func:`truss.dynamics.critical_rate`), δα̂ = 0.001,
max|ψ_A|/δα̂ over the default window ``"first-stroke"`` (to the end of the snap stroke),
maximised over 8 precursor phases
(:func:`truss.dynamics.phase_envelope`, compiled path).

**Differences**: both grow linearly with γ, as the paper says, but their slopes and intercepts
differ (printed below). The intercept (γ = 0) differs because the local theory replaces f(t) by
its quadratic Taylor polynomial at t*; the slopes because the local theory's start τ_i is free
(maximised over a phase period) while the truss's precursor starts at μ0 = 0.35, and because the
truss's maximum is taken over the whole snap stroke. The paper overlays the two without quoting
either. See the reproduction notes, *asymptotics*, for the same comparison at the truss's own
τ_i.
"""

import matplotlib.pyplot as plt
import numpy as np

import asymptotics
from truss import dynamics

GAMMAS = (0.0, 0.25, 0.5, 0.75, 1.0)


def truss_growth(gammas, *, dalpha=1e-3, nphase=8):
    """max|ψ_A|/δα̂ of the linear truss at its adiabatic critical rate, phase-maximised."""
    crit = dynamics.critical_rate()
    exp = dynamics.Experiment(rate=crit.rate, dalpha=dalpha, method="fast")
    out = []
    for g in gammas:
        if g == 0:
            out.append(dynamics.simulate(exp).max_abs_psi_a / dalpha)
        else:
            env = dynamics.phase_envelope(exp.replace(psi_a0=g * dalpha), nphase=nphase)
            out.append(env.envelope / dalpha)
    return np.array(out)


eq = asymptotics.CriticalEquation.from_truss()
local = asymptotics.max_psi_vs_gamma(eq.c, GAMMAS, 3.0)
truss = truss_growth(GAMMAS)
fit_local = np.polyfit(GAMMAS, local["max_psi"], 1)
fit_truss = np.polyfit(GAMMAS, truss, 1)
print(f"c = {eq.c:.5f} (adiabatic truss)")
print(f"local theory: max psi~ = {fit_local[1]:.3f} + {fit_local[0]:.3f} gamma")
print(f"linear truss: max psi~ = {fit_truss[1]:.3f} + {fit_truss[0]:.3f} gamma")

fig, ax = plt.subplots(figsize=(5, 3.6), constrained_layout=True)
ax.plot(GAMMAS, local["max_psi"], "k.-", label="critical equation, phase-optimal")
ax.plot(GAMMAS, truss, "o", color="orange", label="linear truss at |μ̇|_c (8 phases)")
ax.set(xlabel="γ = ψ_A⁰/δα̂", ylabel="max ψ̃ = max ψ_A/δα̂", title="(b)")
ax.legend(fontsize=7)
plt.show()

# %%
# (c) The temporal maxima of φ_δα̂ and of \|φ_osc\| against the start τ_i: φ_δα̂'s maximum
# settles to the slow solution's as τ_i grows, while φ_osc's oscillates with the phase
# (τ_i²/2 per unit τ_i), so at γ > 0 the start matters.

tau_is = np.linspace(1.5, 8.0, 14)
scan = asymptotics.maxima_vs_tau_i(eq.c, tau_is)
fig, ax = plt.subplots(figsize=(5, 3.6), constrained_layout=True)
ax.plot(tau_is, scan["max_phi_da"], "k.-", label="max φ_δα̂")
ax.plot(tau_is, scan["max_abs_phi_osc"], ".-", color="lightcoral", label="max |φ_osc|")
for g in (1.0,):
    tot = [
        asymptotics.temporal_max(asymptotics.CriticalSolution(eq.c, ti), "psi", gamma=g).value
        for ti in tau_is
    ]
    ax.plot(tau_is, tot, lw=0.8, label=f"max ψ̃, γ = {g}")
ax.set(xlabel="τ_i", ylabel="temporal maximum", title="(c)")
ax.legend(fontsize=7)
plt.show()
