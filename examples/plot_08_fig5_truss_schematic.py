"""
Fig. 5: the double-mass von Mises truss
=======================================

**The paper** (Fig. 5) sketches the truss: two masses joined to their clamps by side springs of
rest length l0 and to each other by a central spring of rest length l0c; the clamps impose the
angles α(1 ± δα̂/2) through rotational springs, and the span is shortened by δl = α² μ l.

**The toolkit** draws it from a computed equilibrium of the *exact* (finite-α) truss
(:func:`truss.statics.equilibrium` with ``model="exact"``, which returns the masses'
positions x_L, y_L, x_R, y_R in units of l0), at β = 0.110, L0C = 0.655, in the inverted and
the natural state. α = 0.3 rad and δα̂ = 0.5 are exaggerated so that the angles can be seen;
the paper's analysis uses α → 0 (the reduced models).

**Differences**: none in substance; the paper's sketch is not to scale, this one is (with the
vertical scale stretched 2×).
"""

import matplotlib.pyplot as plt
import numpy as np

from truss import statics

L0C = 0.655


def truss_nodes(mu, state, *, alpha=0.3, dalpha=0.5, beta=0.110, l0c=L0C):
    """The four points (left clamp, left mass, right mass, right clamp) of an equilibrium of
    the exact truss, in units of l0; shape (4, 2)."""
    eq = statics.equilibrium(
        mu, dalpha=dalpha, model="exact", alpha=alpha, beta=beta, l0c=l0c, state=state
    )
    x_l, y_l, x_r, y_r = eq.q[:4]
    span = (2 + l0c) * (1 - alpha**2 * mu)  # l − δl, l = (2 + L0C) l0
    return np.array([[0.0, 0.0], [x_l, y_l], [span - x_r, y_r], [span, 0.0]])


fig, ax = plt.subplots(figsize=(8, 3.4), constrained_layout=True)
alpha, dalpha, mu = 0.3, 0.5, 0.35
for state, color in (("natural", "tab:blue"), ("inverted", "tab:red")):
    p = truss_nodes(mu, state, alpha=alpha, dalpha=dalpha)
    ax.plot(p[:, 0], 2 * p[:, 1], "-", color=color, lw=2, label=f"{state} state")
    ax.plot(p[1:3, 0], 2 * p[1:3, 1], "o", color=color, ms=9)
    print(f"{state:>8}: masses at " + ", ".join(f"({x:.3f}, {y:.3f})" for x, y in p[1:3]))
span = p[3, 0]
for x0, sign, ang in ((0.0, 1, alpha * (1 + dalpha / 2)), (span, -1, alpha * (1 - dalpha / 2))):
    ax.plot([x0, x0 + sign * 0.45], [0, 2 * 0.45 * np.tan(ang)], "k:", lw=1)
    ax.plot([x0], [0], "ks", ms=10)
ax.annotate("α(1 + δα̂/2)", (0.45, 0.2), fontsize=9)
ax.annotate("α(1 − δα̂/2)", (span - 0.9, 0.2), fontsize=9)
ax.annotate("l0", (0.35, -0.5), fontsize=10, color="tab:red")
ax.annotate("l0c", (span / 2 - 0.1, -0.75), fontsize=10, color="tab:red")
ax.annotate("", xy=(span, -1.15), xytext=(0, -1.15), arrowprops={"arrowstyle": "<->"})
ax.text(span / 2, -1.35, "l − δl,  δl = α²μ l,  l = (2 + L0C) l0", ha="center", fontsize=9)
ax.set(xlabel="x / l0", ylabel="2 y / l0 (stretched)", title=f"exact truss, α = {alpha}, μ = {mu}")
ax.set_ylim(-1.5, 0.9)
ax.set_aspect("equal")
ax.legend(loc="upper right", fontsize=8)
plt.show()
