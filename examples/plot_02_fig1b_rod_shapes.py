"""
Fig. 1b: the shape of the snapping arch
=======================================

**The paper** (Fig. 1b) shows simulated shapes of an arch with clamp imperfection δα̂ = 0.1
during snap-through, for a fast rate (the shape stays symmetric), a slow rate (the
imperfection's asymmetry grows) and a slow rate with precursor oscillations (which are
amplified).

**The toolkit** computes the same three runs with the discrete-elastic-rod solver
(:func:`truss.rod.run`, 61 nodes, Newmark-β, step 0.005 t*), unloading both ends symmetrically
from μ0 = 0.35, and draws the centre line at instants of equal end-shortening μ. Rates are per
t* = 0.108 L²√(ρA/B). The precursor is a horizontal body force F = 100 B/L³ acting for 0.05 t*
at the start (the paper does not say how its precursor was excited).

**Differences**: the paper's rates for these panels are not stated (we use 1 and 0.1 per t*),
nor its clamp angle α (we use 0.1 rad) or the instants drawn; the figure is qualitative. Heights
are drawn exaggerated (divided by α).
"""

from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from truss import rod

#: (label, rate per t*, body force in B/L³) of the three rows of the figure
RUNS = (("fast", 1.0, 0.0), ("slow", 0.1, 0.0), ("slow, precursor", 0.1, 100.0))
#: the instants drawn, relative to the snap (t* units; the snap is the upward zero crossing of
#: the midpoint height; the natural state's lowest period is 0.108 t*)
OFFSETS = (-0.3, -0.1, 0.0, 0.1, 0.3)


def shape_runs(runs=RUNS, offsets=OFFSETS, *, mu0=0.35, dalpha=0.1, n_nodes=61, dt=0.005):
    """One rod run per row, run again with the shape recorded at ``t_snap + offsets`` (the
    first run finds t_snap); returns ``{label: RodResult}``."""
    arch = rod.ArchSpec(alpha=0.1, dalpha=dalpha, n_nodes=n_nodes)
    out = {}
    for label, rate, force in runs:
        protocol = rod.Protocol(mu0=mu0, rate=rate, dt=dt, force=force, force_duration=0.05)
        t_snap = rod.run(arch, protocol).t_snap
        times = tuple(max(t_snap + dt_, 0.0) for dt_ in offsets)
        out[label] = rod.run(arch, replace(protocol, shape_times=times))
    return out


results = shape_runs()
for label, res in results.items():
    print(f"{label:>16}: theta_max = {res.theta_max:.4f} rad, mu_snap = {res.mu_snap:.3f}")

# %%
# Each row is one run, each column one instant relative to its snap t_snap (the end-shortening
# there differs from run to run: faster unloading snaps later, at a lower μ). The left clamp is
# steeper (α(1 + δα̂/2)), so the arch leans: slowly unloaded, it passes through a strongly
# asymmetric shape.

fig, axes = plt.subplots(len(RUNS), 1, figsize=(8, 6), sharex=True, constrained_layout=True)
for ax, (label, res) in zip(axes, results.items(), strict=True):
    alpha = res.arch.alpha
    for k, shape in enumerate(res.shapes):
        x, y = shape[:, 0], shape[:, 1] / alpha
        ax.plot(x + 1.15 * k, y, "k-", lw=1.2)
        ax.plot(x[len(x) // 2] + 1.15 * k, y[len(y) // 2], "ro", ms=3)
    ax.set_ylabel("y / (αL)")
    ax.text(0.0, 0.33, f"{label} (|μ̇| = {res.protocol.rate:g} per t*)", fontsize=8)
    ax.set_ylim(-0.45, 0.45)
labels = [f"t_snap {o:+g} t*" for o in OFFSETS]
axes[-1].set_xticks(1.15 * np.arange(len(OFFSETS)) + 0.5, labels)
fig.suptitle("rod, α = 0.1, δα̂ = 0.1: the centre line (red dot: the midpoint)")
plt.show()
