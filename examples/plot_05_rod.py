"""
The arch itself: a discrete-elastic-rod unloading run
=====================================================

The reduced model is checked against the real structure with the compiled discrete-elastic-rod
solver (:mod:`truss.rod`). Here an arch with clamp angle α = 0.1 and imperfection δα̂ = 0.1 is
unloaded symmetrically from μ0 = 0.35 at three rates |μ̇| (per t* = 0.108 L²√(ρA/B)), as in the
paper's Fig. 1c: slow unloading grows the imperfection's asymmetry during snap-through, fast
unloading keeps the shape nearly symmetric.
"""

import matplotlib.pyplot as plt

from truss import rod

arch = rod.ArchSpec(alpha=0.1, dalpha=0.1, n_nodes=61)
fig, ax = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
for rate in (0.1, 0.25, 1.0):
    res = rod.run(arch, rod.Protocol(mu0=0.35, rate=rate, dt=0.005))
    print(
        f"|mu'| = {rate:4} per t*: theta_max = {res.theta_max:.4f} rad, mu_snap = {res.mu_snap:.3f}"
    )
    ax[0].plot(res.mu, res.theta, label=f"|μ̇| = {rate}")
    ax[1].plot(res.mu, res.h / (arch.alpha * arch.length))
ax[0].set(xlabel="μ", ylabel="θ (rad)", title="midpoint angle")
ax[1].set(xlabel="μ", ylabel="h / (αL)", title="midpoint height")
ax[0].invert_xaxis()
ax[1].invert_xaxis()
ax[0].legend()
plt.show()
