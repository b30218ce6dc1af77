"""SymPy derivation of the double-mass von Mises truss and its small-clamp-angle expansion.

Scalings (see :mod:`truss.symbolic._expansion` and ``docs/reproduction/derivation.rst``): lengths
in units of l0, energies in units of k l0² α⁴, natural time t^ = α sqrt(k/m) t, ψ = θ/α,
W = w/(α² l0), μ = δl/(α² l) with l = 2 l0 + l0c, β = 3B/(α² k l0²), L0C = l0c/l0,
δα̂ = δα/α. Sign convention (``"code"``): ψ_A = (θ_L − θ_R)/α.

Importing this package imports SymPy; ``import truss`` does not.
"""

from __future__ import annotations

import sympy as sp

from . import _symbols as symbols
from ._derive import Derivation, derive
from ._expansion import expanded_energy as _expanded_energy
from ._expansion import paper_form
from ._geometry import exact_energy, geometry
from ._geometry import exact_energy_masses as exact_energy_scaled
from ._geometry import exact_lagrangian as _exact_lagrangian

__all__ = [
    "symbols",
    "Derivation",
    "derive",
    "geometry",
    "exact_energy",
    "exact_energy_scaled",
    "exact_lagrangian",
    "expanded_energy",
    "slaved_widths",
    "reduced_energy",
    "coefficients",
    "paper_form",
    "kinetic_energy",
    "equations_of_motion",
]


def exact_lagrangian():
    """(T − U)/(k l0² α⁴) of the exact truss in the masses' coordinates (natural time)."""
    return _exact_lagrangian()


def expanded_energy(convention: str = "code"):
    """The O(α⁴) energy Ũ(ψ_S, ψ_A, W_S, W_A; μ, δα̂, β, L0C), units of k l0² α⁴ (cached)."""
    if convention != "code":
        return _expanded_energy(convention)
    return derive("reduced")["expanded_energy"]


def slaved_widths() -> dict:
    """{"W_S": …, "W_A": …}: the widths (units of α² l0) minimising the O(α⁴) energy."""
    d = derive("reduced")
    return {"W_S": d["W_S"], "W_A": d["W_A"]}


def reduced_energy():
    """Ũ(ψ_S, ψ_A; μ, δα̂, β, L0C), units of k l0² α⁴, code sign convention (cached)."""
    return derive("reduced")["reduced_energy"]


def coefficients() -> dict:
    """{"a0", …, "a4", "b1", …, "b4", "U0"}: exact expressions in β, L0C (U0 also in μ, δα̂)."""
    d = derive("reduced")
    return {k[5:]: v for k, v in d.expressions.items() if k.startswith("coef_")}


def kinetic_energy() -> dict:
    """Kinetic energy T/(k l0² α⁴) of the reduced model, natural time.

    ``{"leading": ψ_S'² + ψ_A'²/4, "next": coefficient of α², "inertial_correction": ...}``.
    """
    d = derive("reduced")
    return {
        "leading": d["kinetic_leading"],
        "next": d["kinetic_next"],
        "inertial_correction": d["inertial_kinetic_correction"],
    }


def equations_of_motion(level: str = "quartic", *, in_coefficients: bool = False) -> dict:
    """First-order system of a model level (``"linear"``, ``"quartic"``, ``"exact"``).

    Returns ``{"states", "params", "rhs", "jac", "potential", "kinetic", "mass"}`` (natural
    time t^; energies in units of k l0² α⁴; ``jac`` row-major, flattened). With
    ``in_coefficients=True`` the reduced levels are written with the coefficient symbols
    a0…b4, U0 (the paper's form), and ``"locals"`` maps each symbol to its value.
    """
    return _equations_of_motion(level, in_coefficients)


def _equations_of_motion(level: str, in_coefficients: bool) -> dict:
    if level not in ("linear", "quartic", "exact"):
        raise ValueError(f"level must be 'linear', 'quartic' or 'exact' (got {level!r})")
    d = derive("exact" if level == "exact" else "reduced")
    keys = ("states", "params", "rhs", "jac", "potential", "kinetic", "mass")
    out = {k: d[f"{level}_{k}"] for k in keys}
    locals_ = {pair[0]: pair[1] for pair in d[f"{level}_locals"]}
    if in_coefficients or not locals_:
        out["locals"] = locals_
        return out
    for k in ("rhs", "jac"):
        out[k] = tuple(sp.expand(e.xreplace(locals_)) for e in out[k])
    for k in ("potential", "kinetic"):
        out[k] = sp.expand(out[k].xreplace(locals_))
    return out
