"""The cached derivation: every expression the toolkit needs, derived once and stored on disk."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import sympy as sp

from . import _cache
from . import _equations as E
from . import _expansion as X
from ._symbols import COEFFICIENT_SYMBOLS

__all__ = ["Derivation", "derive", "MODELS"]

MODELS = ("reduced", "exact")
ORDERS = (4,)


@dataclass(frozen=True)
class Derivation:
    """The result of :func:`derive`: named SymPy expressions and how they were obtained.

    Attributes
    ----------
    model : str
        ``"reduced"`` or ``"exact"``.
    expressions : dict
        Name -> SymPy expression (or tuple of expressions).
    key : str
        The cache key (SHA-256 of the inputs).
    source : str
        ``"cache"`` (loaded) or ``"derived"`` (computed now).
    seconds : float
        Wall time of the load or of the derivation.
    """

    model: str
    expressions: dict = field(repr=False)
    key: str
    source: str
    seconds: float

    def __getitem__(self, name):
        return self.expressions[name]


def _derive_reduced(order: int, convention: str) -> dict:
    energy = X.expanded_energy(convention)
    widths = X.slaved_widths(energy, convention)
    reduced = X.reduced_energy(energy, widths, convention)
    table = X.coefficient_table(reduced, convention)
    kin = X.expanded_kinetic_energy(convention, order=order + 2)
    out = {
        "expanded_energy": energy,
        "W_S": widths["W_S"],
        "W_A": widths["W_A"],
        "reduced_energy": reduced,
        "kinetic_leading": kin[0],
        "kinetic_next": kin[2],
        "inertial_kinetic_correction": X.inertial_kinetic_correction(convention),
    }
    out.update({f"coef_{k}": v for k, v in table.items()})
    # The model equations are written with the coefficient symbols a0..b4, U0 (the paper's form);
    # "{level}_locals" gives their values in terms of beta, L0C (and mu, dalpha for U0).
    symbolic_form = X.paper_form(None, convention)
    for level in ("linear", "quartic"):
        spec = E.reduced_model(level, symbolic_form)
        out.update(_model_entries(level, spec))
        out[f"{level}_locals"] = tuple(sp.Tuple(c, table[c.name]) for c in COEFFICIENT_SYMBOLS)
    return out


def _model_entries(level: str, spec: dict) -> dict:
    states = spec["states"]
    rhs = sp.Matrix(spec["rhs"])
    jac = rhs.jacobian(sp.Matrix(states))
    return {
        f"{level}_states": tuple(states),
        f"{level}_params": tuple(spec["params"]),
        f"{level}_rhs": tuple(spec["rhs"]),
        f"{level}_jac": tuple(jac),
        f"{level}_potential": spec["potential"],
        f"{level}_kinetic": spec["kinetic"],
        f"{level}_mass": tuple(sp.sympify(m) for m in spec["mass"]),
    }


def _derive_exact(order: int, convention: str) -> dict:
    red = derive("reduced", order=order, convention=convention)
    widths = {"W_S": red["W_S"], "W_A": red["W_A"]}
    spec = E.exact_model()
    out = _model_entries("exact", spec)
    out["exact_locals"] = ()
    conv = E.exact_conversions(widths)
    out["to_reduced"] = tuple(conv["to_reduced"])
    out["from_widths"] = tuple(conv["from_widths"])
    out["from_widths_args"] = tuple(conv["from_widths_args"])
    out["from_slaved"] = tuple(conv["from_slaved"])
    return out


def derive(
    model: str = "reduced", *, order: int = 4, convention: str = "code", cache: bool = True
) -> Derivation:
    """Derive (or load from the disk cache) every expression of a model.

    Parameters
    ----------
    model : {"reduced", "exact"}
        ``"reduced"``: the O(α⁴) expansion, slaved widths, reduced energy, coefficients a0…b4,
        U0, kinetic energy, and the linear and quartic equations of motion. ``"exact"``: the
        finite-α truss in the masses' coordinates and its conversions to/from the reduced
        variables.
    order : int
        Order in α of the energy expansion (only the leading order, 4, is implemented).
    convention : {"code", "paper"}
        Sign convention of ψ_A (see :mod:`truss.symbolic._expansion`); the generated code uses
        ``"code"``.
    cache : bool
        Use the disk cache (``$VMTRUSS_CACHE_DIR`` or ``~/.cache/vmtruss``).

    Returns
    -------
    Derivation
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS} (got {model!r})")
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS} (got {order!r})")
    if convention not in X.CONVENTIONS:
        raise ValueError(f"convention must be one of {X.CONVENTIONS} (got {convention!r})")
    key, inputs = _cache.cache_key({"model": model, "order": order, "convention": convention})
    t0 = time.perf_counter()
    if cache:
        loaded = _cache.load(key)
        if loaded is not None:
            return Derivation(model, loaded, key, "cache", time.perf_counter() - t0)
    builder = _derive_reduced if model == "reduced" else _derive_exact
    expressions = builder(order, convention)
    seconds = time.perf_counter() - t0
    if cache:
        _cache.store(key, inputs, expressions)
    return Derivation(model, expressions, key, "derived", seconds)
