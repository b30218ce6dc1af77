"""
Writing a critical-rate analysis script
=======================================

A script that answers "what is the critical unloading rate |μ̇|_c of the truss, and how sure
are we?" should say, for every number, its unit, the convention it was obtained in (model
level, start protocol, μ0), its tolerance and an error estimate, and check it by an
independent route. This one does, in five steps; copy it and change the experiment.
"""

# %%
# 1. Describe the experiment once
# -------------------------------
# The model level, the start protocol and μ0 are part of the answer: the "adiabatic" start is
# protocol-free (the same |μ̇|_c for every μ0); "rest", "slow-manifold" and "ramp" are not
# (see :doc:`/choosing`). Rates are per t_osc unless ``time_unit="natural"``.

import json

import numpy as np

import truss
from truss import dynamics

base = truss.Experiment(mu0=0.35, model="linear", protocol="adiabatic", rtol=1e-10)

# %%
# 2. Compute, with the error estimate
# -----------------------------------
# :func:`truss.dynamics.critical_rate` returns the rate, κ = f''(t*) and c with their error
# estimates (``crit.errors["rate"]`` is the sum of the changes when the integration tolerances
# and the root-finding tolerance are tightened; ``error_budget`` gives its parts).

crit = dynamics.critical_rate(base)
print(crit)

# %%
print(crit.error_budget)

# %%
# 3. Check by an independent route
# --------------------------------
# At the critical rate the minimum over the trajectory of f(ψ_S(t); μ(t)), the coefficient
# of ψ_A, touches zero: just below it f goes negative (a growth interval), just above it does not.

for factor in (1 - 1e-4, 1 + 1e-4):
    f_min, t_min, _ = dynamics.min_f(base.replace(rate=crit.rate * factor))
    print(f"rate = {factor:.4f} |mu'|_c: min f = {f_min:+.3e}")

# %%
# and c is a0 t_osc/√κ (κ per t_osc²) with a0 = β/3:

print(np.isclose(crit.c, base.beta / 3 * base.t_osc / np.sqrt(crit.kappa_t_osc), rtol=1e-12))

# %%
# 4. Vary what the answer depends on
# ----------------------------------
# The start protocol matters away from the adiabatic one; a short scan over μ0 shows how much
# (each point is one root solve, a few tenths of a second).

for protocol in ("adiabatic", "slow-manifold"):
    for mu0 in (0.3, 0.35, 0.5):
        cr = dynamics.critical_rate(base.replace(protocol=protocol, mu0=mu0))
        rate = f"|mu'|_c = {cr.rate:.6f} ± {cr.errors['rate']:.1g} per t_osc"
        print(f"{protocol:>13}, mu0 = {mu0}: {rate}")

# %%
# 5. Write the answer with its provenance
# ---------------------------------------
# The experiment's fields (``as_dict``) are the convention; ``vmtruss critical-rate
# --experiment FILE`` reads the same object back.

answer = {
    "quantity": "critical unloading rate |mu'|_c",
    "value": crit.rate,
    "error_estimate": crit.errors["rate"],
    "unit": "per t_osc",
    "t_osc_natural_time_units": crit.experiment.t_osc,
    "kappa_per_t_osc2": crit.kappa,
    "c": crit.c,
    "experiment": base.as_dict(),
}
print(json.dumps(answer, indent=1))
