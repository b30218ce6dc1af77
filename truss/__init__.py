"""vmtruss: the double-mass von Mises truss for the snap-through of an imperfectly clamped arch.

Public API (re-exported explicitly below). Sub-packages:

``truss.symbolic``
    SymPy derivation of the exact truss and its small-clamp-angle expansion.
``truss.codegen``
    Generation (and on-disk caching) of numerical code from the symbolic equations.
"""

from ._validate import ParameterError

__version__ = "0.1.0"

__all__ = ["ParameterError", "__version__"]
