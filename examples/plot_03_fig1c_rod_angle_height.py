"""
Fig. 1c: mid-point angle and height of the rod against μ
========================================================

**The paper** (Fig. 1c) plots the central angle θ and height h of an arch with δα̂ = 0.1 as
the end-shortening μ decreases at several rates: slower rates give larger mid-point angles.

**The toolkit** runs the compiled discrete-elastic-rod solver (:func:`truss.rod.run`): clamp
angle α = 0.1 rad, δα̂ = 0.1, 61 nodes, Newmark-β with step 0.005 t*, both ends moving at half
speed from rest at μ0 = 0.35, at three rates |μ̇| per t* = 0.108 L²√(ρA/B). θ is in rad, h in
units of αL.

**Differences**: the paper's rates and α for this panel are not stated; the trend (slow
unloading grows the imperfection's asymmetry, fast unloading keeps the shape nearly symmetric
and snaps later) is reproduced. θ_max here is over the default window (one t* beyond the snap).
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
