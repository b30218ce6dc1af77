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

Each :class:`Quantity` lists the rungs that can compute it, in ladder order; the quantities
themselves are described by the layer that asks for them (:mod:`truss.sections`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = ["OWN_SOLVERS", "REDUCED_RUNGS", "RUNGS", "Quantity", "next_rung", "rung_index"]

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


#: The rungs that reduce the exact truss in the clamp angle α: their error against it is the
#: measured reduction error ``C α^q`` of the quantity.
REDUCED_RUNGS: tuple[str, ...] = ("closed-form", "linear", "quartic")

#: The rungs that are solved by their own method, without an integration tolerance.
OWN_SOLVERS: dict[str, str] = {"closed-form": "closed-form", "rod": "newmark"}


def _no_error(rung, request, outcome, models):
    return 0.0


def _no_notes(rung):
    return ()


def _no_limits(models):
    return ""


@dataclass(frozen=True)
class Quantity:
    """A quantity the engine can be asked for, described by its caller.

    The engine knows the ladder, not the quantities: each one brings the rungs that can
    compute it and the parts of its error model that are its own.

    Attributes
    ----------
    name : str
        Its key in scenes (``[accuracy]`` table) and in ``choices``.
    description : str
        What it is, with its unit.
    rungs : tuple of str
        The rungs that can compute it, cheapest first (a subset of :data:`RUNGS`).
    integrates : bool
        Whether computing it needs a time integration.
    reduction_keys : tuple of str
        The keys of its measured reduction laws (``ErrorModels.reduction``), applied on the
        :data:`REDUCED_RUNGS`; empty: no reduction error.
    solvers : dict of str to str
        Rungs solved by their own method (no tolerance), besides :data:`OWN_SOLVERS`.
    precisions : tuple of (str, float)
        The methods of its own solver, cheapest first, each with the relative accuracy it is
        trusted to (measured): the engine takes the cheapest that meets the accuracy asked for
        (empty: the one method of :attr:`solvers`).
    a_posteriori : callable
        ``a_posteriori(rung, request, outcome, models)``: the model error per point that
        depends on the computed outcome (relative, added to the reduction error).
    limits : callable
        ``limits(models)``: the validity limits of its error models, in words (for messages).
    notes : callable
        ``notes(rung)``: remarks added to the reason of a choice on ``rung``.
    """

    name: str
    description: str
    rungs: tuple[str, ...]
    integrates: bool
    reduction_keys: tuple[str, ...] = ()
    solvers: dict = field(default_factory=dict)
    precisions: tuple = ()
    a_posteriori: Callable = _no_error
    limits: Callable = _no_limits
    notes: Callable = _no_notes

    def solver(self, rung: str) -> str | None:
        """The own method of ``rung`` for this quantity (None: integrated with a tolerance)."""
        return self.solvers.get(rung, OWN_SOLVERS.get(rung))
