"""
Fig. 6a: the critical parabolic-cylinder equation
=================================================

**The paper** (Fig. 6a) plots φ_δα̂ (black) and φ_osc (light-red dashed), the two parts of the
solution ψ̃ = φ_δα̂ + γ φ_osc of the critical equation ψ̃'' = c − τ²ψ̃ (eq. CriticalEqn), and ψ̃
for several γ = ψ_A⁰/δα̂, with the temporal maxima marked.

**The toolkit** solves the equation in closed form with the parabolic cylinder functions
D_{−1/2}((±1+i)τ) (:class:`asymptotics.CriticalSolution`, mpmath at 20 digits), with c taken
from the truss's critical trajectory (first-order slow-manifold start at μ0 = 0.35) and the
"consistent" initial data at τ = −τ_i, τ_i = 4.

**Differences**: the paper puts the initial data at τ_i in one place and −τ_i in another, and
its printed slope −2c/τ_i³ has the wrong sign at −τ_i; its quoted maxima (1.41, 1.17) occur only
for particular τ_i (the Fig. 6b–c example scans τ_i). See the reproduction notes, *asymptotics*.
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
