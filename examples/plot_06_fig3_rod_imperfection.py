"""
Fig. 3: growth of the imperfection's asymmetry, and its collapse
================================================================

**The paper** (Fig. 3) simulates an arch with clamp imperfection δα̂ and no precursor
(θ_osc = 0): (a)i θ against μ at |μ̇| = 0.25 for several δα̂, (a)ii the curves collapse when
θ is divided by δα = α δα̂; (b)i θ_max against |μ̇| for several δα̂, (b)ii the growth
G = θ_max/δα collapses too, with a small divergence at the smallest rates "which we attribute to
non-linearity".

**The toolkit** runs the discrete-elastic-rod arch (:func:`truss.rod.run`, α = 0.1, 61 nodes,
step 0.005 t*, rates per t* = 0.108 L²√(ρA/B)), both ends moving at half speed from rest at
μ0 = 0.35. θ_max is taken up to the end of the snap motion (window ``"snap"``) and one t*
beyond the snap (``"through-snap"``).

**Differences**: the paper's δα̂ values are not legible in the source; we use 0.001, 0.01 and
0.1. The collapse is exact in the linear regime: the rod's response is odd in δα̂ (mirror
symmetry, checked exactly by the tests), so θ/δα differs between imperfections only at order
δα̂². As for Fig. 2, most of the rod's growth happens after the snap (window "through-snap").
"""

import matplotlib.pyplot as plt
import numpy as np

from truss import rod

DALPHAS = (0.001, 0.01, 0.1)
RATES = (0.05, 0.1, 0.25, 0.5, 1.0)  # per t*


def imperfect_run(rate, dalpha, *, window="through-snap", mu0=0.35, n_nodes=61, dt=0.005):
    """One rod unloading run of an imperfect arch without precursor (RodResult)."""
    arch = rod.ArchSpec(alpha=0.1, dalpha=dalpha, n_nodes=n_nodes)
    return rod.run(arch, rod.Protocol(mu0=mu0, rate=rate, dt=dt, window=window))


def growth_table(rates=RATES, dalphas=DALPHAS, **kw):
    """G = θ_max/δα for each rate (rows) and imperfection (columns)."""
    return np.array([[imperfect_run(r, d, **kw).growth for d in dalphas] for r in rates])


runs = [imperfect_run(0.25, d) for d in DALPHAS]
fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
for d, res in zip(DALPHAS, runs, strict=True):
    keep = res.t <= res.window[1]
    axes[0].plot(res.mu[keep], res.theta[keep], lw=1, label=f"δα̂ = {d:g}")
    axes[1].plot(res.mu[keep], res.theta[keep] / res.arch.delta_alpha, lw=1)
    print(f"dalpha = {d:g}: G = theta_max/dalpha = {res.growth:.3f}, mu_snap = {res.mu_snap:.4f}")
axes[0].set(xlabel="μ", ylabel="θ (rad)", title="(a)i |μ̇| = 0.25 per t*")
axes[1].set(xlabel="μ", ylabel="θ / δα", title="(a)ii rescaled by δα = αδα̂")
for ax in axes:
    ax.invert_xaxis()
axes[0].legend(fontsize=7)
plt.show()

# %%
# (b) The maximum against the rate: raw θ_max grows with δα̂, G = θ_max/δα collapses; the
# largest imperfection departs from the others where θ_max is no longer small.

fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
for window, style in (("through-snap", "o-"), ("snap", "s:")):
    growth = growth_table(window=window)
    for j, d in enumerate(DALPHAS):
        label = f"δα̂ = {d:g}, {window}"
        axes[0].loglog(RATES, growth[:, j] * 0.1 * d, style, label=label)
        axes[1].loglog(RATES, growth[:, j], style, label=label)
axes[0].set(xlabel="|μ̇| (per t*)", ylabel="θ_max (rad)", title="(b)i raw")
axes[1].set(xlabel="|μ̇| (per t*)", ylabel="G = θ_max / δα", title="(b)ii rescaled")
axes[1].legend(fontsize=6)
plt.show()
