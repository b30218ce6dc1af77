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
load_model(name)
    The generated module of a model level: ``"linear"``, ``"quartic"`` or ``"exact"``.
load_coefficients()
    The generated ``coefficients`` module (a0…a4, b1…b4, U0, slaved widths).
generate(root=None), check(root=None)
    Regenerate the files, or list those that are out of date.
"""

from __future__ import annotations

import importlib

from ..validation import as_choice

__all__ = ["MODEL_NAMES", "load_model", "load_coefficients", "generate", "check"]

MODEL_NAMES = ("linear", "quartic", "exact")


def load_model(name: str):
    """The generated module of model ``name`` (``"linear"``, ``"quartic"``, ``"exact"``).

    Each module exposes ``STATES``, ``PARAMS``, ``NSTATE``, ``NPARAM``, ``rhs(t, y, *params)``,
    ``jac(t, y, *params)``, ``potential(y, *params)`` and ``kinetic(y, *params)`` (natural time,
    energies in units of k l0² α⁴); ``exact`` also has ``to_reduced``, ``from_reduced`` and
    ``from_widths``.
    """
    as_choice("model", name, MODEL_NAMES)
    return importlib.import_module(f"truss._generated.{name}")


def load_coefficients():
    """The generated module ``truss._generated.coefficients``."""
    return importlib.import_module("truss._generated.coefficients")


def generate(root=None, *, cache: bool = True):
    """Regenerate every generated file (source tree, or ``root``); returns the changed paths."""
    from ._generate import write_files  # lazy: regenerating imports SymPy

    return write_files(root, cache=cache)


def check(root=None, *, cache: bool = True) -> list[str]:
    """Relative paths of generated files that are missing or differ from a fresh generation."""
    from ._generate import check_files  # lazy: regenerating imports SymPy

    return check_files(root, cache=cache)
