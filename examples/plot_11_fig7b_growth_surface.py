"""
Fig. 7b: the growth G(γ; |μ̇|) at δα̂ = 0.2, rod and truss
==========================================================

**The paper** (Fig. 7) compares the experiments of Huang *et al.* (2024) with simulations:
(a) θ_max against the rate with several δα̂ and no precursor; (b) with δα̂ = 0.2 and the measured
precursor amplitudes, the surface of the growth G = θ_max/δα over γ = θ_osc/δα and the rate.

**Cannot be reproduced**: the experimental points (the measured θ_max and θ_osc of each run);
their data are not published with the paper and are not shipped here. Panel (a)'s simulated
curves are those of the Fig. 3 example at other δα̂.

**The toolkit** computes the simulated surface of (b) two ways: the discrete-elastic-rod arch
(:func:`truss.rod.run`, α = 0.1, 61 nodes, step 0.005 t*, rates per t*, precursor by a
horizontal body force F for 0.05 t*, window ``"through-snap"``, one precursor phase; γ is
the measured θ_osc/δα of each run: the sudden start of the ends excites a precursor of its own,
larger at faster rates, as the paper notes for the experiments), and the quartic truss
(:func:`truss.dynamics.phase_envelope`, compiled path, ψ_A⁰ = γ δα̂, 8 phases, start from
rest at μ0 = 0.35 as the rod, the default window ``"first-stroke"``, rates per t_osc; one
t_osc beyond the snap the truss's |ψ_A| is often still growing, so that window would measure
its own length). The rod's G is
θ_max/δα, the truss's max|ψ_A|/δα̂; they are different geometric measures of the asymmetry (the
rod-versus-truss check maps them with a factor c, see :func:`truss.rod.compare_with_truss`).

**Differences**: the surface is drawn as one curve per γ. Beyond the missing data, δα̂ = 0.2
is not small: the quartic (not the linear) truss is used, and the collapse by δα of Fig. 3 no
longer holds exactly.
"""

import matplotlib.pyplot as plt
import numpy as np

from truss import dynamics, rod

RATES = (0.1, 0.25, 0.5, 1.0)
FORCES = (0.0, 40.0, 120.0)  # rod precursor pulses, B/L³
GAMMAS = (0.0, 0.5, 1.0)  # truss ψ_A⁰/δα̂


def rod_surface(rates=RATES, forces=FORCES, *, dalpha=0.2, n_nodes=61, dt=0.005):
    """γ = θ_osc/δα and G = θ_max/δα of the rod, arrays (rate, force)."""
    arch = rod.ArchSpec(alpha=0.1, dalpha=dalpha, n_nodes=n_nodes)
    runs = [
        [rod.run(arch, rod.Protocol(rate=r, dt=dt, force=f, force_duration=0.05)) for f in forces]
        for r in rates
    ]
    gamma = np.array([[x.theta_osc / arch.delta_alpha for x in row] for row in runs])
    growth = np.array([[x.growth for x in row] for row in runs])
    return gamma, growth


def truss_surface(rates=RATES, gammas=GAMMAS, *, dalpha=0.2, nphase=8):
    """max|ψ_A|/δα̂ of the quartic truss, array (rate, γ), phase-maximised for γ > 0."""
    exp = dynamics.Experiment(
        rate=1.0,
        dalpha=dalpha,
        model="quartic",
        protocol="rest",
        method="fast",
    )
    out = np.empty((len(rates), len(gammas)))
    for i, r in enumerate(rates):
        for j, g in enumerate(gammas):
            e = exp.replace(rate=r, psi_a0=g * dalpha)
            if g == 0:
                out[i, j] = dynamics.simulate(e).max_abs_psi_a / dalpha
            else:
                out[i, j] = dynamics.phase_envelope(e, nphase=nphase).envelope / dalpha
    return out


gamma_rod, growth_rod = rod_surface()
growth_truss = truss_surface()
for j, f in enumerate(FORCES):
    print(
        f"rod F = {f:g}: gamma = {np.round(gamma_rod[:, j], 3)}, "
        f"G = {np.round(growth_rod[:, j], 2)}"
    )
for j, g in enumerate(GAMMAS):
    print(f"truss gamma = {g:g}: G = {np.round(growth_truss[:, j], 2)}")

fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
for j in range(len(FORCES)):
    label = f"γ ≈ {np.median(gamma_rod[:, j]):.2f}"
    axes[0].loglog(RATES, growth_rod[:, j], "o-", label=label)
for j, g in enumerate(GAMMAS):
    axes[1].loglog(RATES, growth_truss[:, j], "s-", label=f"γ = {g:g}")
axes[0].set(xlabel="|μ̇| (per t*)", ylabel="G = θ_max/δα", title="rod, δα̂ = 0.2")
axes[1].set(xlabel="|μ̇| (per t_osc)", ylabel="max|ψ_A|/δα̂", title="quartic truss, δα̂ = 0.2")
axes[0].legend(fontsize=7)
axes[1].legend(fontsize=7)
plt.show()
