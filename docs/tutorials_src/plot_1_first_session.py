"""
A first session in Python
=========================

The README's tour, run as it is, with what it prints. Every rate states its time unit:
``time_unit="t_osc"`` (the paper's t̃ = t̂/t_osc, the default) or ``"natural"``
(t̂ = α√(k/m)·t). Results print as short summaries with their units and, where the toolkit
estimates them, their integration errors (``±``: twice the change when the tolerances are
tightened a hundredfold).
"""

# %%
# The derivation
# --------------
# SymPy derives the truss from its exact geometry and expands it for small clamp angle; the
# coefficients are exact expressions in β and L0C (importing :mod:`truss.symbolic` imports
# SymPy; nothing else does).

import truss
from truss import dynamics, statics, symbolic

coefficients = symbolic.coefficients()
print(coefficients["a3"], "|", coefficients["b1"])

# %%
# The generated code of one model level: ``rhs(t, y, *params)`` in SciPy's convention.

model = truss.load_model("linear")
print(model.NAME, model.STATES, model.PARAMS)

# %%
# Statics
# -------
# The closed-form critical points at the paper's β = 0.110, L0C = 0.655: the pitchfork μ_c, the
# fold μ*, and t_osc, the period of the natural state's symmetric mode at μ = 1/4 in natural time.

cp = statics.critical_points()
print(f"mu_c = {cp.mu_c:.5f}, mu* = {cp.mu_star:.5f}, t_osc = {cp.t_osc:.4f} natural time")

# %%
# One unloading experiment
# ------------------------
# A :class:`truss.Experiment` is immutable and validated when built; every entry point takes
# one. ``method="fast"`` integrates in compiled code.

exp = truss.Experiment(rate=0.05, dalpha=1e-3, psi_a0=1e-3, protocol="adiabatic", method="fast")
res = dynamics.simulate(exp)
print(res)

# %%
# ``replace`` gives a changed copy; a bad value is one clear error naming the field:

faster = dynamics.simulate(exp.replace(rate=0.5))
print(f"max|psi_A| = {faster.max_abs_psi_a:.6g} ± {faster.errors['max_abs_psi_a']:.1g}")
try:
    exp.replace(rate=-1)
except truss.ParameterError as err:
    print("ParameterError:", err)

# %%
# The critical rate
# -----------------
# The protocol-free ("adiabatic") critical trajectory; rate per t_osc, κ per t_osc².

crit = dynamics.critical_rate()
print(crit)

# %%
# The critical parabolic-cylinder equation
# ----------------------------------------

import asymptotics  # noqa: E402

eq = asymptotics.CriticalEquation.from_truss()
sol = asymptotics.CriticalSolution(eq.c, tau_i=4.0)
print(sol)
print(asymptotics.temporal_max(sol, "phi_da"))

# %%
# The rod and a sweep
# -------------------
# One discrete-elastic-rod run (rates per t*; angles in rad). Its :meth:`summary` holds the
# headline values; without a precursor pulse θ_osc is only the start-up wobble, so the growth
# G = θ_max/δα is the measure, not the amplification.

from truss import rod, sweeps  # noqa: E402

run = rod.run(rod.ArchSpec(alpha=0.1, dalpha=1e-3), rod.Protocol(mu0=0.35, rate=0.1))
print({k: run.summary()[k] for k in ("theta_max", "growth", "mu_snap", "t_snap", "time_unit")})

# %%
# A sweep is a labelled :class:`xarray.Dataset` over (rate, dalpha, gamma, phase):

ds = sweeps.sweep(
    [0.05, 0.1, 0.5], phase=sweeps.phase_grid(8), dalpha=1e-3, gamma=[0, 1], progress=False
)
print(ds)
