"""
The critical parabolic-cylinder equation
========================================

At the critical rate the asymmetry obeys ψ̃'' = c − τ²ψ̃ locally (the paper's eq. CriticalEqn),
with c and the time scale taken from the truss's critical trajectory. Its solution splits into
φ_δα̂ (imperfection) and γ φ_osc (precursor oscillation), both in closed form with the parabolic
cylinder functions D_{−1/2}((±1+i)τ) (mpmath, at explicit precision).
"""

import matplotlib.pyplot as plt
import numpy as np

import asymptotics

eq = asymptotics.CriticalEquation.from_truss(protocol="slow-manifold", mu0=0.35)
print(f"c = {eq.c:.5f} (paper: {asymptotics.PAPER_VALUES.c}), kappa = {eq.kappa:.5f}")

sol = asymptotics.CriticalSolution(eq.c, tau_i=4.0, digits=20, basis="real")
tau = np.linspace(-4.0, 4.0, 241)
fig, ax = plt.subplots(figsize=(5, 3.5), constrained_layout=True)
ax.plot(tau, sol.evaluate(tau, "phi_da"), "k", label="φ_δα̂")
ax.plot(tau, sol.evaluate(tau, "phi_osc"), "--", color="lightcoral", label="φ_osc")
for gamma in (0.25, 0.5):
    ax.plot(tau, sol.evaluate(tau, "psi", gamma=gamma), lw=0.8, label=f"ψ̃, γ = {gamma}")
ax.set(xlabel="τ", ylabel="ψ̃", title="critical equation, τ_i = 4")
ax.legend()
plt.show()
