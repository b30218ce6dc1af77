"""
Fig. 8: the phase of the precursor, and the envelope
====================================================

**The paper** (Fig. 8, Appendix B) simulates a perfect arch (δα̂ = 0) at |μ̇| = 0.1 started at
slightly different μ0, which changes the phase of the precursor oscillation when the arch reaches
μ_c and so the maximum asymmetry (a); for each rate it runs several phases and takes the
largest amplification as the envelope (b: red circles, each phase; black squares, the envelope).

**The toolkit** does the same with the discrete-elastic-rod arch (:func:`truss.rod.run`,
α = 0.1, 61 nodes, step 0.005 t*, rates per t*): a horizontal body-force pulse F = 2 B/L³ for
0.05 t* starts the precursor, and μ0 = 0.35 + k |μ̇| T/n (k = 0…n−1, T = 0.11 t*, about one period
of the lowest antisymmetric mode) shifts the phase over one period, as in the paper. θ_max is
taken over the window ``"through-snap"`` (one t* beyond the snap). The truss's envelope is the
:func:`truss.dynamics.phase_envelope` of the Fig. 2c example.

**Differences**: the paper does not give its μ0 values or its number of phases; we use n = 6.
Shifting μ0 also changes the distance to μ_c by up to |μ̇| T (0.11 at |μ̇| = 1), which the
paper's method shares (the rod-versus-truss check holds μ0 fixed and delays the start instead).
"""

import matplotlib.pyplot as plt
import numpy as np

from truss import rod

RATES = (0.1, 0.25, 0.5, 1.0)  # per t*
PERIOD = 0.11  # t*: about one period of the lowest antisymmetric mode


def phase_runs(rate, *, n_phase=6, force=2.0, n_nodes=61, dt=0.005):
    """Rod runs at δα̂ = 0 from μ0 = 0.35 + k·rate·PERIOD/n_phase; a list of RodResult."""
    arch = rod.ArchSpec(alpha=0.1, dalpha=0.0, n_nodes=n_nodes)
    mu0s = 0.35 + rate * PERIOD * np.arange(n_phase) / n_phase
    return [
        rod.run(arch, rod.Protocol(mu0=m, rate=rate, dt=dt, force=force, force_duration=0.05))
        for m in mu0s
    ]


runs = phase_runs(0.1)
fig, ax = plt.subplots(figsize=(5.5, 3.5), constrained_layout=True)
for r in runs:
    keep = r.t <= r.window[1]
    ax.plot(
        r.mu[keep] - 0.25, r.theta[keep] / r.theta_osc, lw=0.8, label=f"μ0 = {r.protocol.mu0:.4f}"
    )
ax.set(xlabel="μ − μ_c", ylabel="θ / θ_osc", title="(a) δα̂ = 0, |μ̇| = 0.1 per t*")
ax.invert_xaxis()
ax.legend(fontsize=6)
plt.show()

# %%
# (b) The amplification of every phase (circles) and their maximum, the envelope (squares).

fig, ax = plt.subplots(figsize=(5.5, 3.5), constrained_layout=True)
for rate in RATES:
    amp = [r.amplification for r in phase_runs(rate)]
    ax.semilogx([rate] * len(amp), amp, "o", color="tab:red", mfc="none")
    ax.semilogx([rate], [max(amp)], "ks")
    print(f"|mu'| = {rate}: A per phase {np.round(amp, 2)}, envelope {max(amp):.2f}")
ax.set(xlabel="|μ̇| (per t*)", ylabel=r"$\mathcal{A}$ = θ_max / θ_osc", title="(b) rod, δα̂ = 0")
plt.show()
