"""
Equilibria, the pitchfork and the fold
======================================

The inverted state of the perfect truss loses stability to the antisymmetric mode at μ_c and
the symmetric branch folds at μ*. An imperfection δα̂ unfolds the pitchfork: the inverted branch
then ends at a fold μ_fold(δα̂) with μ_fold − μ_c ∝ |δα̂|^(2/3). Continuation is pseudo-arclength
on the generated quartic model.
"""

import matplotlib.pyplot as plt

from truss import statics

cp = statics.critical_points(beta=0.110, l0c=0.655)
print(f"mu_c = {cp.mu_c:.10f}, mu* = {cp.mu_star:.10f}, t_osc = {cp.t_osc:.4f} (natural time)")

fig, ax = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
for dalpha in (0.0, 0.01, 0.05):
    br = statics.branch(0.40, mu_min=0.2, mu_max=0.45, dalpha=dalpha, model="quartic")
    ax[0].plot(br.mu, br.q[:, 0], label=f"δα̂ = {dalpha:g}")
    ax[1].plot(br.mu, br.q[:, 1])
ax[0].axvline(cp.mu_c, color="k", lw=0.5)
ax[0].set(xlabel="μ", ylabel="ψ_S", title="inverted branch")
ax[1].set(xlabel="μ", ylabel="ψ_A", title="its asymmetry")
ax[0].legend()
plt.show()
