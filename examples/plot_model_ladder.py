"""
The model ladder: measured error models and speed against error
================================================================

The engine (:mod:`truss.engine`) picks, for each quantity a scene asks for, the cheapest rung
of the ladder ``closed-form → linear → quartic → exact → rod`` whose *measured* error model
meets the accuracy target. This example draws the data those choices rest on, read from the file
shipped with the package (``truss/engine/data/error_models.json``, rewritten by
``python -m truss.measurement refit``):

* the reduction error of the reduced models against the exact truss, against the clamp angle α,
  with its fitted law ``C α^q`` (q = 2 is the order of the small-α expansion);
* the linear model's error against the quartic model, against its own max|ψ_A|;
* time per run against error for every integration path (the work-precision rows that
  ``vmtruss bench`` measures).
"""

import json

import numpy as np
from matplotlib import pyplot as plt

from truss.engine import DATA_FILE, MODEL_SAFETY, load_error_models

models = load_error_models()
print("fitted at", models.provenance.get("date"), "on", models.provenance.get("machine"))

# %%
# Reduction error: reduced model against the exact truss
# -------------------------------------------------------
# Each point is a measurement at one clamp angle; the line is the envelope law the engine uses
# (times its safety factor), fitted where the reduced model is still a small correction.
data = json.loads(DATA_FILE.read_text())
fig, ax = plt.subplots(figsize=(6, 4))
for key, entry in data["reduction"].items():
    pts = np.array([p[:2] for p in entry["points"]])
    law = models.reduction[key]
    line = ax.loglog(
        pts[:, 0], pts[:, 1], "o", label=f"{key}: C={law.coefficient:.3g}, q={law.order:.2f}"
    )[0]
    a = np.geomspace(law.x_min, law.x_max, 20)
    ax.loglog(a, MODEL_SAFETY * law(a), "-", color=line.get_color(), lw=1)
    print(f"{key:14s} C = {law.coefficient:.4g}  order = {law.order:.3f}  alpha <= {law.x_max:g}")
ax.set(
    xlabel="clamp angle α (rad)",
    ylabel="relative error of the reduced model",
    title="reduction error, against the exact truss",
)
ax.legend(fontsize=7)

# %%
# Linearisation error: linear against quartic
# --------------------------------------------
# The paper's equations drop the ψ_A³ term that saturates the growth. Their error grows with
# max|ψ_A|; beyond max|ψ_A| = 0.1 (or above 1 per t_osc, where the snap jumps to the next
# oscillation) the engine does not use them.
lin = np.array(data["linear"]["points"])
fig, ax = plt.subplots(figsize=(6, 4))
sc = ax.scatter(lin[:, 0], np.maximum(lin[:, 1], 1e-16), c=np.log10(lin[:, 2]), s=12)
m = np.geomspace(models.linear.x_min, models.linear_m_max, 30)
ax.loglog(m, MODEL_SAFETY * models.linear(m), "k-", lw=1, label="engine's bound")
ax.axvline(models.linear_m_max, color="k", ls=":", lw=1)
ax.set(
    xscale="log",
    yscale="log",
    xlabel="max|ψ_A| of the linear model",
    ylabel="relative error against the quartic model",
)
fig.colorbar(sc, label="log10 rate (per t_osc)")
ax.legend(fontsize=7)
print(
    f"linear: C = {models.linear.coefficient:.3g}, order = {models.linear.order:.2f}, "
    f"scatter {models.linear.scatter:.2g}"
)

# %%
# Speed against error
# -------------------
# Medians over repeats, every path measured side by side in one run (seconds are the machine's
# of the measurement; their ratios are what matter).
rows = data["work_precision"]
fig, axes = plt.subplots(1, 3, figsize=(13, 4))
for ax, quantity in zip(axes, ("max_abs_psi_a", "phi_da", "theta_max"), strict=True):
    sel = [r for r in rows if r["quantity"] == quantity]
    for key in dict.fromkeys((r["path"], r["model"], r.get("nodes")) for r in sel):
        pts = sorted(
            (r for r in sel if (r["path"], r["model"], r.get("nodes")) == key),
            key=lambda r: -r["tolerance"],
        )
        ax.loglog(
            [max(r["error"], 1e-16) for r in pts],
            [r["seconds"] for r in pts],
            "o-",
            label=f"{key[0]} ({key[1]})" + (f", {key[2]} nodes" if key[2] else ""),
        )
    ax.set(xlabel="relative error", ylabel="seconds per run", title=quantity)
    ax.legend(fontsize=6)
fig.tight_layout()
