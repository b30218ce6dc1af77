"""Numerical code generated from the symbolic truss equations.

The generated modules (``truss/_generated``) and C++ headers (``cpp/generated``) are checked in;
regenerate them with ``python -m truss.codegen`` (``--check`` only verifies that they are up to
date). Loading a generated model needs only NumPy: SymPy is imported only to regenerate.
The text is deterministic (independent of the hash seed and of whether the derivation came
from the cache); it may change with the SymPy version (printing and CSE), which is why the
files are checked in. Each file records ``INPUT_HASH``, the SHA-256 of the derivation and
code-generation sources that produced it.

Public API
----------
load_model(name), MODELS
    The generated module of a model level: ``"linear"``, ``"quartic"`` or ``"exact"``.
load_coefficients(), coefficients(beta, l0c)
    The generated ``coefficients`` module (a0…a4, b1…b4, U0, slaved widths), and its values.
param_vector(model, ...), is_reduced(model)
    A model's parameter tuple in its ``PARAMS`` order; whether it is a reduced (ψ_S, ψ_A) model.
generate(root=None), check(root=None)
    Regenerate the files, or list those that are out of date.
"""

from __future__ import annotations

from ._models import (
    MODELS,
    REDUCED_MODELS,
    coefficient_values,
    is_reduced,
    load_coefficients,
    load_model,
    param_vector,
)

__all__ = [
    "MODELS",
    "REDUCED_MODELS",
    "check",
    "coefficient_values",
    "generate",
    "is_reduced",
    "load_coefficients",
    "load_model",
    "param_vector",
]


def generate(root=None, *, cache: bool = True):
    """Regenerate every generated file (source tree, or ``root``); returns the changed paths."""
    from ._generate import write_files  # lazy: regenerating imports SymPy

    return write_files(root, cache=cache)


def check(root=None, *, cache: bool = True) -> list[str]:
    """Relative paths of generated files that are missing or differ from a fresh generation."""
    from ._generate import check_files  # lazy: regenerating imports SymPy

    return check_files(root, cache=cache)
