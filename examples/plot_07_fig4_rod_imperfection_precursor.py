"""
Fig. 4: imperfection and precursor together
===========================================

**The paper** (Fig. 4) simulates an arch with δα̂ = 0.001 and precursor oscillations of several
sizes θ_osc: (a) larger precursors give larger θ_max; (b) the amplification
𝒜 = θ_max/θ_osc converges, for θ_osc ≳ 10⁻³ (= δα̂), to that of the perfect arch (black
squares, from Huang *et al.* 2024): a large enough precursor dominates and the imperfection no
longer matters.

**The toolkit** runs the discrete-elastic-rod arch (:func:`truss.rod.run`, α = 0.1, 61 nodes,
step 0.005 t*, rates per t*), the precursor excited by a horizontal body force F (B/L³) for
0.05 t* at μ0 = 0.35 before the ends move, θ_max over the window ``"through-snap"`` (one t*
beyond the snap). The perfect arch (δα̂ = 0, largest F) is the reference.

**Differences**: the paper's θ_osc values are not stated with the figure; ours (10⁻⁵ to 10⁻³
rad) are set by F. Here δα = α δα̂ = 10⁻⁴ rad, so "θ_osc ≳ δα" means θ_osc ≳ 10⁻⁴ rad. Single
runs at one precursor phase (the paper does not state its phase either).
"""

import matplotlib.pyplot as plt
import numpy as np

from truss import rod

FORCES = (0.05, 0.5, 5.0)  # body force of the pulse, B/L³
RATES = (0.05, 0.1, 0.25, 0.5, 1.0)  # per t*


def amplification_table(rates=RATES, forces=FORCES, *, dalpha=1e-3, n_nodes=61, dt=0.005):
    """θ_max, θ_osc (rad) for each rate (rows) and force (columns) at imperfection ``dalpha``."""
    arch = rod.ArchSpec(alpha=0.1, dalpha=dalpha, n_nodes=n_nodes)
    runs = [
        [rod.run(arch, rod.Protocol(rate=r, dt=dt, force=f, force_duration=0.05)) for f in forces]
        for r in rates
    ]
    theta_max = np.array([[x.theta_max for x in row] for row in runs])
    theta_osc = np.array([[x.theta_osc for x in row] for row in runs])
    return theta_max, theta_osc


theta_max, theta_osc = amplification_table()
ref_max, ref_osc = amplification_table(forces=FORCES[-1:], dalpha=0.0)
for j, f in enumerate(FORCES):
    print(f"F = {f:g}: theta_osc = {np.median(theta_osc[:, j]):.2e} rad (median over rates)")

fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
for j in range(len(FORCES)):
    label = f"θ_osc ≈ {np.median(theta_osc[:, j]):.0e} rad"
    axes[0].loglog(RATES, theta_max[:, j], "o-", label=label)
    axes[1].loglog(RATES, theta_max[:, j] / theta_osc[:, j], "o-", label=label)
axes[1].loglog(RATES, ref_max[:, 0] / ref_osc[:, 0], "ks", mfc="none", label="δα̂ = 0")
axes[0].set(xlabel="|μ̇| (per t*)", ylabel="θ_max (rad)", title="(a) δα̂ = 0.001")
axes[1].set(xlabel="|μ̇| (per t*)", ylabel=r"$\mathcal{A}$ = θ_max / θ_osc", title="(b)")
axes[1].legend(fontsize=7)
plt.show()
