"""Access to the compiled core ``truss._rodcore`` and translation of its errors.

C++ ``std::invalid_argument`` arrives as :class:`ValueError` and is re-raised as
:class:`truss.ParameterError`; a solver failure (``std::runtime_error``) as
:class:`RodSolverError`. Both keep the C++ message.
"""

from __future__ import annotations

import contextlib

from .._compiled import rodcore
from ..validation import ParameterError

__all__ = ["RodSolverError", "RodWarning", "core", "translate_errors", "make_config"]


class RodSolverError(RuntimeError):
    """The rod solver failed (Newton did not converge even after step halving, ...)."""


class RodWarning(UserWarning):
    """A rod result outside its validated range (a coarse mesh, a snap past μ = 0, ...)."""


def core():
    """The compiled module ``truss._rodcore`` (ImportError with a hint if it is not built)."""
    return rodcore()


@contextlib.contextmanager
def translate_errors():
    """Turn the core's ValueError/RuntimeError into ParameterError/RodSolverError."""
    try:
        yield
    except ParameterError:
        raise
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    except RuntimeError as exc:
        if isinstance(exc, RodSolverError):
            raise
        raise RodSolverError(str(exc)) from None


def make_config(arch, protocol=None, **overrides):
    """Build a core ``ArchConfig`` (nondimensional: L = B = ρA = 1) from the dataclasses.

    Times are converted from t* units to the core's unit ``L²√(ρA/B)``.
    """
    rc = core()
    c = rc.ArchConfig()
    c.n_nodes = arch.n_nodes
    c.extensibility = arch.extensibility
    c.alpha = arch.alpha
    c.dalpha = arch.dalpha
    if protocol is not None:
        ts = protocol.t_star
        c.mu0 = protocol.mu0
        c.rate = protocol.rate
        c.t_star = ts
        c.protocol = 0 if protocol.loading == "symmetric" else 1
        c.t_ramp = protocol.t_ramp * ts
        c.t_hold = protocol.t_hold * ts
        c.force = protocol.force
        c.force_start = protocol.force_start * ts
        c.force_duration = protocol.force_duration * ts
        c.damping = protocol.damping / ts
        c.scheme = 0 if protocol.scheme == "newmark" else 1
        c.dt = protocol.dt * ts
        c.shape_times = [float(x) * ts for x in protocol.shape_times]
    for k, v in overrides.items():
        setattr(c, k, v)
    return c
