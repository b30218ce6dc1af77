"""
Amplification against unloading rate and the critical rate
==========================================================

Unloading at a constant rate |μ̇| (per t_osc, the paper's time unit) from the inverted state at
μ0 = 0.35 with a precursor oscillation ψ_A⁰ and no imperfection (the paper's Fig. 2c and
appendix B): for each rate the amplification 𝒜 = max|ψ_A|/ψ_A⁰ is maximised over the phase of
the precursor oscillation. Slow unloading amplifies strongly; the critical rate |μ̇|_c, at which
the minimum of f(ψ_S(t); μ(t)) along the trajectory just touches zero, separates the regimes.
The start is on the slow manifold (no start-up oscillation), as in the paper's local analysis.
"""

import matplotlib.pyplot as plt
import numpy as np

from truss import dynamics

crit = dynamics.critical_rate(mu0=0.35, protocol="slow-manifold")
print(
    f"|mu'|_c = {crit.rate:.7f} per t_osc, kappa = {crit.kappa:.4f} per t_osc^2, c = {crit.c:.4f}"
)

rates = np.geomspace(0.03, 1.0, 12)
amplification = [
    dynamics.phase_envelope(
        r, psi_a0=1e-4, protocol="slow-manifold", nphase=6, method="fast", refine=False
    ).amplification
    for r in rates
]

fig, ax = plt.subplots(figsize=(5, 3.5), constrained_layout=True)
ax.loglog(rates, amplification, "o-", label="envelope over phase")
ax.axvline(crit.rate, color="k", ls="--", lw=0.8, label="critical rate")
ax.set(xlabel="|μ̇| (per t_osc)", ylabel="𝒜 = max|ψ_A| / ψ_A⁰", title="linear model, δα̂ = 0")
ax.legend()
plt.show()
