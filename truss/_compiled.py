"""The compiled extensions, loaded on first use.

``truss._odecore`` (the fast path's integrator) and ``truss._rodcore`` (the rod solver) are
built by the package's build (scikit-build-core) or in place by CMake. They load when first
used, so that the parts of the toolkit that do not need them (the symbolic layer, the SciPy
reference path) work in a source tree without a build; a missing extension is an
:class:`ImportError` that says how to build it.
"""

from __future__ import annotations

import functools
import importlib

__all__ = ["odecore", "rodcore"]

_BUILD = (
    "install the package with `pip install .`, or build in place with "
    "`cmake -S . -B build/dev -G Ninja && cmake --build build/dev`"
)


@functools.cache
def _load(name: str, needed_for: str):
    try:
        return importlib.import_module(f"truss.{name}")
    except ImportError as exc:
        raise ImportError(
            f"the compiled {needed_for} truss.{name} is not built ({exc}): {_BUILD}"
        ) from exc


def odecore():
    """The compiled integrator of the fast path, ``truss._odecore``."""
    return _load("_odecore", "fast path")


def rodcore():
    """The compiled discrete-elastic-rod solver, ``truss._rodcore``."""
    mod = _load("_rodcore", "rod solver")
    if not hasattr(mod, "run_arch"):  # a stale build from before the arch solver
        raise ImportError(f"truss._rodcore is a stale build without run_arch: {_BUILD}")
    return mod
