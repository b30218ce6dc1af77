"""The model ladder: the rungs, what each can answer, and their order of cost.

From the cheapest to the most complete:

``closed-form``
    Closed forms in the coefficients a_i, b_i of the reduced energy (μ_c, μ*, t_osc, the shallow
    arch's bifurcations) and the closed-form solution of the critical parabolic-cylinder
    equation. No integration. Exact for the reduced model (α → 0); its error against the exact
    truss is the reduction error, O(α²).
``linear``
    The paper's equations: the reduced model linearised in ψ_A (dyn1B, dyn2B). Its error
    against the quartic model grows with max|ψ_A|.
``quartic``
    The full quartic reduced model (every term of the small-α expansion kept). Its error
    against the exact truss is O(α²).
``exact``
    The truss at finite clamp angle α, from its exact geometry (no expansion in α).
``rod``
    The discrete-elastic-rod model of the arch itself (:mod:`truss.rod`).

Each :class:`Quantity` lists the rungs that can compute it, in ladder order.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["RUNGS", "Quantity", "QUANTITIES", "next_rung", "rung_index"]

#: The rungs, cheapest first (the ``model`` of a choice is one of these).
RUNGS: tuple[str, ...] = ("closed-form", "linear", "quartic", "exact", "rod")


def rung_index(rung: str) -> int:
    """Position of ``rung`` on the ladder (0 is the cheapest)."""
    return RUNGS.index(rung)


def next_rung(rung: str, rungs: tuple[str, ...] | None = None) -> str | None:
    """The rung above ``rung`` among ``rungs`` (default: the whole ladder), or None."""
    rungs = RUNGS if rungs is None else rungs
    above = [r for r in rungs if rung_index(r) > rung_index(rung)]
    return above[0] if above else None


@dataclass(frozen=True)
class Quantity:
    """A quantity a scene can ask for.

    Attributes
    ----------
    name : str
        Its key in scenes (``[accuracy]`` table) and in ``choices``.
    description : str
        What it is, with its unit.
    rungs : tuple of str
        The rungs that can compute it, cheapest first.
    integrates : bool
        Whether computing it needs a time integration.
    """

    name: str
    description: str
    rungs: tuple[str, ...]
    integrates: bool


#: The quantities of the shipped report sections, by name.
QUANTITIES: dict[str, Quantity] = {
    q.name: q
    for q in (
        Quantity(
            "critical_points",
            "mu_c, mu_star (dimensionless end-shortenings) and t_osc (natural time units) of the "
            "perfect truss",
            ("closed-form", "exact"),
            False,
        ),
        Quantity(
            "critical_rate",
            "the adiabatic critical unloading rate |mu'|_c per t_osc, with kappa and c (on the "
            "perfect, symmetric trajectory psi_A = 0, where the linear and quartic models agree; "
            "the exact truss has no critical-rate solver)",
            ("linear",),
            True,
        ),
        Quantity(
            "amplification",
            "max|psi_A| over the window (and amplification, growth) against the unloading rate",
            ("linear", "quartic", "exact"),
            True,
        ),
        Quantity(
            "critical_equation",
            "the temporal maxima of the critical parabolic-cylinder equation (closed form)",
            ("closed-form",),
            False,
        ),
        Quantity(
            "rod_check",
            "the discrete-elastic-rod arch: thresholds, snap mu, amplification and growth",
            ("rod",),
            True,
        ),
    )
}
