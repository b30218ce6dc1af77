"""
Fig. 2c (truss analogue): amplification against the rate, and the critical rate
===============================================================================

**The paper** (Fig. 2c, Fig. 8b) shows, for the rod, the maximum asymmetry growing as the rate
falls, and (Section "Simple model") explains it with the truss: below the critical rate |μ̇|_c
the coefficient f of ψ_A becomes negative for a while and ψ_A grows; it quotes
|μ̇|_c ≈ 0.96, κ = 0.819 and c ≈ 0.385.

**The toolkit** unloads the linear truss (the paper's equations dyn1B, dyn2B) at a constant
rate |μ̇| per t_osc from μ0 = 0.35 with a precursor ψ_A⁰ = 10⁻⁴ and no imperfection, started
on the first-order slow manifold (no start-up oscillation); for each rate the amplification
𝒜 = max|ψ_A|/ψ_A⁰ is maximised over 6 precursor phases (compiled path,
:func:`truss.dynamics.phase_envelope`). :func:`truss.dynamics.critical_rate` finds the rate at
which the minimum of f(ψ_S(t); μ(t)) along the trajectory just touches zero.

**Differences**: c and κ are reproduced to 1 %, but the critical rate is about 0.105 per t_osc,
not 0.96, in every protocol and time unit (κ/|μ̇|_c², independent of the time unit, is about 74
computed against 0.89 printed): see the reproduction notes, *dynamics*. The truss's 𝒜 is
max|ψ_A|/ψ_A⁰, not the rod's θ_max/θ_osc (the Fig. 2 example).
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
ax.set(
    xlabel="|μ̇| (per t_osc)",
    ylabel=r"$\mathcal{A}$ = max|ψ_A| / ψ_A⁰",
    title="linear model, δα̂ = 0",
)
ax.legend()
plt.show()
