"""Access to the generated model modules, their coefficients and parameter vectors.

The equations of motion are never re-typed anywhere: every numerical statement about a model
goes through its generated module (``truss._generated.<name>``), loaded here. Loading needs only
NumPy; SymPy is imported only to regenerate.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

from ..constants import BETA, L0C
from ..validation import ParameterError, as_choice, as_finite, as_positive

__all__ = [
    "MODELS",
    "REDUCED_MODELS",
    "coefficient_values",
    "is_reduced",
    "load_coefficients",
    "load_model",
    "param_vector",
]

#: Model levels: the paper's linear-in-ψ_A equations, the full quartic reduced model, the exact
#: finite-α truss.
MODELS: tuple[str, ...] = ("linear", "quartic", "exact")
REDUCED_MODELS: tuple[str, ...] = ("linear", "quartic")


def load_model(name: str):
    """The generated module of model ``name`` (``"linear"``, ``"quartic"``, ``"exact"``).

    Each module exposes ``STATES``, ``PARAMS``, ``NSTATE``, ``NPARAM``, ``rhs(t, y, *params)``,
    ``jac(t, y, *params)``, ``potential(y, *params)`` and ``kinetic(y, *params)`` (natural time,
    energies in units of k l0² α⁴); ``exact`` also has ``to_reduced``, ``from_reduced`` and
    ``from_widths``.
    """
    as_choice("model", name, MODELS)
    return importlib.import_module(f"truss._generated.{name}")


def load_coefficients():
    """The generated module ``truss._generated.coefficients`` (a0…a4, b1…b4, U0, widths)."""
    return importlib.import_module("truss._generated.coefficients")


def is_reduced(name: str) -> bool:
    """True for the reduced (ψ_S, ψ_A) models."""
    return name in REDUCED_MODELS


@lru_cache(maxsize=256)
def _coefficients(beta: float, l0c: float) -> dict:
    mod = load_coefficients()
    return {k: float(v) for k, v in mod.coefficients(beta, l0c).items()}


def coefficient_values(beta: float = BETA, l0c: float = L0C) -> dict:
    """Coefficients a0..a4, b1..b4 of the reduced energy (generated from the symbolic layer).

    Parameters
    ----------
    beta, l0c : float
        β (bending-to-stretching ratio) and L0C (dimensionless), both > 0.
    """
    beta = as_positive("beta", beta)
    l0c = as_positive("l0c", l0c)
    return dict(_coefficients(beta, l0c))


def param_vector(
    model: str, *, mu: float, dalpha: float, beta: float, l0c: float, alpha: float | None
) -> tuple:
    """The parameter tuple of a generated model in its ``PARAMS`` order.

    ``alpha`` (the clamp angle in radians) is required by, and only by, the exact model.
    """
    mod = load_model(model)
    values = {
        "mu": as_finite("mu", mu),
        "dalpha": as_finite("dalpha", dalpha),
        "beta": as_positive("beta", beta),
        "l0c": as_positive("l0c", l0c),
    }
    if "alpha" in mod.PARAMS:
        if alpha is None:
            raise ParameterError("alpha (clamp angle, radians) is required by the exact model")
        values["alpha"] = as_positive("alpha", alpha)
    try:
        return tuple(values[p] for p in mod.PARAMS)
    except KeyError as exc:  # pragma: no cover - contract violation by the generated code
        raise RuntimeError(f"generated model {model!r} has an unknown parameter {exc}") from None
