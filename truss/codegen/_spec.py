"""What is generated: the model specifications assembled from :func:`truss.symbolic.derive`."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import sympy as sp

from ._models import MODELS

__all__ = ["ModelSpec", "CODE_NAMES", "model_specs", "input_hash", "MODEL_NAMES"]

MODEL_NAMES = MODELS  # the generated model modules

CODE_NAMES = {
    "psi_S": "psi_s",
    "psi_A": "psi_a",
    "dpsi_S": "dpsi_s",
    "dpsi_A": "dpsi_a",
    "W_S": "w_s",
    "W_A": "w_a",
    "dW_S": "dw_s",
    "dW_A": "dw_a",
    "mu": "mu",
    "dmu": "dmu",
    "dalpha": "dalpha",
    "beta": "beta",
    "L0C": "l0c",
    "alpha": "alpha",
    "x_L": "x_l",
    "y_L": "y_l",
    "x_R": "x_r",
    "y_R": "y_r",
    "dx_L": "dx_l",
    "dy_L": "dy_l",
    "dx_R": "dx_r",
    "dy_R": "dy_r",
    **{c: c for c in ("a0", "a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4")},
    "U0": "u0",
}

DESCRIPTIONS = {
    "psi_s": "symmetric angle ψ_S = (θ_L + θ_R)/(2α) (natural state > 0, inverted < 0)",
    "psi_a": "antisymmetric angle ψ_A = (θ_L − θ_R)/α (dimensionless; > 0: left side steeper)",
    "dpsi_s": "dψ_S/dt^, natural time t^ = α sqrt(k/m) t",
    "dpsi_a": "dψ_A/dt^, natural time",
    "w_s": "symmetric width W_S (units of α² l0)",
    "w_a": "antisymmetric width W_A (units of α² l0)",
    "dw_s": "dW_S/dt^, natural time",
    "dw_a": "dW_A/dt^, natural time",
    "mu": "end-shortening μ = δl/(α² l), l = 2 l0 + l0c (dimensionless)",
    "dmu": "dμ/dt^, natural time",
    "dalpha": "clamp imperfection δα̂ = δα/α (clamps at α(1 ± δα̂/2), + on the left)",
    "beta": "bending stiffness β = 3B/(α² k l0²)",
    "l0c": "L0C = l0c/l0, central/side natural lengths",
    "alpha": "mean clamp angle α (radians)",
    "x_l": "left mass: horizontal distance from the left clamp (units of l0)",
    "y_l": "left mass: height above the clamps (units of l0)",
    "x_r": "right mass: horizontal distance from the right clamp, towards the centre (units of l0)",
    "y_r": "right mass: height above the clamps (units of l0)",
    "dx_l": "dx_l/dt^, natural time",
    "dy_l": "dy_l/dt^, natural time",
    "dx_r": "dx_r/dt^, natural time",
    "dy_r": "dy_r/dt^, natural time",
}

SUMMARIES = {
    "linear": "Reduced truss model, linear in ψ_A: the paper's equations dyn1B and dyn2B.",
    "quartic": "Reduced truss model with every term of the O(α⁴) reduced energy.",
    "exact": "Exact finite-α double-mass von Mises truss in the masses' coordinates.\n\n"
    "Each mass is measured from its own clamp (exact for uniformly moving clamps). In double\n"
    "precision the stretching forces carry an absolute round-off of ~1e-16/α² (natural-time\n"
    "acceleration units), equivalent to perturbing a length by ~1e-16 l0: use α ≳ 1e-2 when\n"
    "comparing with the reduced models at the 1e-10 level.",
}


@dataclass
class ModelSpec:
    """Everything the printers need for one model level."""

    name: str
    states: tuple
    params: tuple
    rhs: tuple
    jac: tuple
    potential: sp.Expr
    kinetic: sp.Expr
    summary: str
    energy_scale: str
    locals: tuple = ()  # ((symbol, value), ...): coefficient definitions used by the bodies
    extras: dict = field(default_factory=dict)  # name -> (args, exprs, doc)


def code_name(sym) -> str:
    return CODE_NAMES[sym.name]


def input_hash() -> str:
    """SHA-256 of the derivation and code-generation sources (what the generated files encode)."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    for sub in ("symbolic", "codegen"):
        for path in sorted((root / sub).glob("*.py")):
            if path.name in ("_paper.py", "__init__.py", "__main__.py"):
                continue  # not inputs of the generated text
            h.update(f"{sub}/{path.name}".encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def model_specs(cache: bool = True) -> dict:
    """ModelSpec for each of ``MODEL_NAMES`` plus the coefficient expressions."""
    from ..symbolic import derive  # lazy: the symbolic layer imports SymPy

    red = derive("reduced", cache=cache)
    exa = derive("exact", cache=cache)
    scale = "k l0² α⁴ (the reduced model's energy unit)"
    specs = {}
    for level, d in (("linear", red), ("quartic", red), ("exact", exa)):
        specs[level] = ModelSpec(
            name=level,
            states=d[f"{level}_states"],
            params=d[f"{level}_params"],
            rhs=d[f"{level}_rhs"],
            jac=d[f"{level}_jac"],
            potential=d[f"{level}_potential"],
            kinetic=d[f"{level}_kinetic"],
            summary=SUMMARIES[level],
            energy_scale=scale,
            locals=tuple((pair[0], pair[1]) for pair in d[f"{level}_locals"]),
        )
    coefficients = {k[5:]: red[k] for k in red.expressions if k.startswith("coef_")}
    extras = {
        "to_reduced": exa["to_reduced"],
        "from_widths": exa["from_widths"],
        "from_widths_args": exa["from_widths_args"],
        "from_slaved": exa["from_slaved"],
    }
    widths = (red["W_S"], red["W_A"])
    return {"models": specs, "coefficients": coefficients, "exact_extras": extras, "widths": widths}
