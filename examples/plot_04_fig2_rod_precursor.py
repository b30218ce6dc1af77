"""
Fig. 2: precursor oscillations of a perfect arch, and their collapse
====================================================================

**The paper** (Fig. 2, after Huang *et al.* 2024) simulates a perfectly clamped arch (δα̂ = 0)
with precursor oscillations of amplitude θ_osc: (a) at |μ̇| = 0.1 the mid-point angle θ grows
strongly near μ_c = 1/4, (b) at |μ̇| = 0.5 it does not; (ii) θ/θ_osc collapses the curves, so the
amplification 𝒜 = θ_max/θ_osc is the measure of asymmetry; (c) θ_max grows as |μ̇| decreases.

**The toolkit** runs the discrete-elastic-rod arch (:func:`truss.rod.run`, α = 0.1, 61 nodes,
step 0.005 t*, rates per t* = 0.108 L²√(ρA/B)). The precursor is excited by a horizontal body
force F (B/L³) acting for 0.05 t* at μ0 = 0.35 before the ends move (about half the period of the
lowest antisymmetric mode, so that mode carries most of it); θ_osc is half the peak-to-peak of θ
over one antisymmetric period after the pulse. θ_max is taken over two windows: up to the end
of the snap motion (``"snap"``: the first maximum of the midpoint height h after it crosses
zero) and one t* beyond the snap (``"through-snap"``).

**Differences**: (1) in this rod the precursor is barely amplified up to the end of the snap
motion (𝒜 ≈ 1.0–1.2 at every rate); the large growth appears only after the snap, in the
natural state, whose 2:1 internal resonance (symmetric period 0.054 t*, antisymmetric 0.109 t*)
pumps the antisymmetric mode parametrically. The paper's Fig. 2c does not say which window its
θ_max uses; its numbers are reached only with the "through-snap" window, i.e. by a different
mechanism than the local analysis near μ_c (see the reproduction notes, *rod*). (2) The paper
does not say how its precursor was excited or at which phase; 𝒜 depends on that phase (Fig. 8
example). (3) The collapse (ii) holds because at δα̂ = 0 the antisymmetric motion is linear in
θ_osc while it is small; the tests check it to a fraction of a percent.
"""

import matplotlib.pyplot as plt
import numpy as np

from truss import rod

FORCES = (0.5, 1.0, 2.0)  # body force of the pulse, B/L³: three sizes of θ_osc
RATES = (0.05, 0.1, 0.25, 0.5, 1.0)  # per t*


def precursor_run(
    rate, force, *, window="through-snap", mu0=0.35, n_nodes=61, dt=0.005, dalpha=0.0
):
    """One rod unloading run with a precursor pulse; returns its :class:`truss.rod.RodResult`."""
    arch = rod.ArchSpec(alpha=0.1, dalpha=dalpha, n_nodes=n_nodes)
    protocol = rod.Protocol(
        mu0=mu0, rate=rate, dt=dt, force=force, force_duration=0.05, window=window
    )
    return rod.run(arch, protocol)


def theta_max_table(rates=RATES, forces=FORCES, **kw):
    """θ_max and θ_osc (rad) for each rate (rows) and force (columns)."""
    runs = [[precursor_run(r, f, **kw) for f in forces] for r in rates]
    theta_max = np.array([[x.theta_max for x in row] for row in runs])
    theta_osc = np.array([[x.theta_osc for x in row] for row in runs])
    return theta_max, theta_osc


mu_c = rod.shallow_bifurcation()[1]  # 1/4, the shallow arch's pitchfork
curves = {rate: [precursor_run(rate, f) for f in FORCES] for rate in (0.1, 0.5)}

fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex="col", constrained_layout=True)
for col, (rate, runs) in enumerate(curves.items()):
    for f, res in zip(FORCES, runs, strict=True):
        t0 = res.protocol.pulse_end
        keep = (res.t >= t0) & (res.t <= res.window[1])
        label = f"θ_osc = {res.theta_osc:.1e} rad"
        axes[0, col].plot(res.mu[keep] - mu_c, res.theta[keep], lw=1, label=label)
        axes[1, col].plot(res.mu[keep] - mu_c, res.theta[keep] / res.theta_osc, lw=1)
        for ax in axes[:, col]:
            ax.axvline(res.mu_snap - mu_c, color="grey", lw=0.5)
        print(
            f"|mu'| = {rate}: F = {f}, theta_osc = {res.theta_osc:.3e}, A = {res.amplification:.2f}"
        )
    axes[0, col].set_title(f"({'ab'[col]}) |μ̇| = {rate} per t* (grey: the snap)")
    axes[0, col].set_ylabel("θ (rad)")
    axes[1, col].set_ylabel(r"θ / θ_osc")
    axes[1, col].set_xlabel("μ − μ_c")
    axes[1, col].invert_xaxis()
axes[0, 0].legend(fontsize=7)
plt.show()

# %%
# (c) The maximum angle against the rate, raw and divided by θ_osc, in both windows: the
# amplification :math:`\mathcal{A}` is independent of θ_osc; it is about 1 up to the end of the
# snap motion and grows as the rate falls only when the window includes the motion after it.

fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
for window, style in (("through-snap", "o-"), ("snap", "s:")):
    theta_max, theta_osc = theta_max_table(forces=FORCES[::2], window=window)
    for j, f in enumerate(FORCES[::2]):
        label = f"F = {f:g} B/L³, {window}"
        axes[0].loglog(RATES, theta_max[:, j], style, label=label)
        axes[1].semilogx(RATES, theta_max[:, j] / theta_osc[:, j], style, label=label)
axes[0].set(xlabel="|μ̇| (per t*)", ylabel="θ_max (rad)", title="(c)i raw")
axes[1].set(xlabel="|μ̇| (per t*)", ylabel=r"$\mathcal{A}$ = θ_max / θ_osc", title="(c)ii rescaled")
axes[1].legend(fontsize=7)
plt.show()
