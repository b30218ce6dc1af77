"""The definition of a sweep: what is computed, independent of where and in what order.

A :class:`SweepDefinition` holds the model family (``"truss"`` or ``"rod"``), the template of
every grid point (a :class:`truss.Experiment`, or a :class:`RodTemplate` of the rod's
:class:`~truss.rod.ArchSpec` and :class:`~truss.rod.Protocol`) and the four grid axes. It is
frozen and hashed canonically (:attr:`SweepDefinition.digest`, SHA-256 of a sorted JSON text
with every float written exactly), so a store records what it holds and refuses a different
definition.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass

import numpy as np

from ..dynamics import Experiment
from ..rod import ArchSpec, Protocol
from ..validation import ParameterError, as_in_range

__all__ = ["SweepDefinition", "RodTemplate", "MODELS", "grid_dims", "differences"]

#: Model families of a sweep.
MODELS: tuple[str, ...] = ("truss", "rod")
#: Schema of the canonical text (changes when the stored layout changes).
SCHEMA: int = 1


def grid_dims(amp_name: str) -> tuple[str, str, str, str]:
    """The grid's dimensions for an amplitude axis named ``amp_name``."""
    return ("rate", "dalpha", amp_name, "phase")


@dataclass(frozen=True)
class RodTemplate:
    """The shared part of every rod point of a sweep.

    Parameters
    ----------
    arch : truss.rod.ArchSpec
        The strip; its ``dalpha`` is replaced by the grid's.
    protocol : truss.rod.Protocol
        The unloading; its ``rate``, ``force``, ``force_duration`` and ``t_hold`` are set per
        point (rate per t*, the pulse of the precursor and the hold that sets its phase).
    error_estimate : bool
        Estimate the time-discretisation error of every value from a second run at half the
        time step (``2 |v(dt) - v(dt/2)|``; three times the cost), unless ``accuracy`` or
        ``mesh_error`` hands the estimate to the rod's own error control.
    accuracy : float, optional
        The rod's error-controlled mode (:func:`truss.rod.run` ``accuracy=``): the time step
        is halved until the estimated relative error of θ_max is at most this; the values are
        those of the finer run and ``<name>_error`` its estimate (time, plus mesh with
        ``mesh_error``).
    mesh_error : bool
        Add the rod's Richardson estimate of the mesh error (:func:`truss.rod.run`
        ``mesh_error=``; needs at least 41 nodes).
    """

    arch: object
    protocol: object
    error_estimate: bool = True
    accuracy: float | None = None
    mesh_error: bool = False

    def __post_init__(self):

        if not isinstance(self.arch, ArchSpec) or not isinstance(self.protocol, Protocol):
            raise ParameterError("RodTemplate needs a truss.rod.ArchSpec and a truss.rod.Protocol")
        if not isinstance(self.error_estimate, bool | np.bool_):
            raise ParameterError(
                f"error_estimate must be True or False (got {self.error_estimate!r})"
            )
        object.__setattr__(self, "error_estimate", bool(self.error_estimate))
        if self.accuracy is not None:
            acc = as_in_range("accuracy", self.accuracy, 0.0, 0.5, lo_open=True)
            object.__setattr__(self, "accuracy", acc)
        object.__setattr__(self, "mesh_error", bool(self.mesh_error))

    @property
    def rod_control(self) -> bool:
        """Whether the error estimate is the rod's own (``accuracy`` or ``mesh_error``)."""
        return self.accuracy is not None or self.mesh_error

    @property
    def estimates(self) -> bool:
        return self.error_estimate or self.rod_control

    def as_dict(self) -> dict:
        """JSON-able fields (the swept protocol fields are left out)."""
        proto = dataclasses.asdict(self.protocol)
        for key in ("rate", "force", "force_duration", "t_hold"):
            proto.pop(key)
        proto["shape_times"] = list(proto["shape_times"])
        arch = dataclasses.asdict(self.arch)
        arch.pop("dalpha")
        out = {"arch": arch, "protocol": proto, "error_estimate": self.error_estimate}
        if self.rod_control:  # absent otherwise: stores of plain sweeps keep their digest
            out.update(accuracy=self.accuracy, mesh_error=self.mesh_error)
        return out


#: Experiment fields that are grid axes (left out of the template's canonical text).
_SWEPT = ("rate", "dalpha", "psi_a0", "phase")


@dataclass(frozen=True)
class SweepDefinition:
    """One sweep: model family, template and grid ``rate × dalpha × amplitude × phase``.

    Parameters
    ----------
    model : {"truss", "rod"}
    template : truss.Experiment or RodTemplate
        The fields shared by every point (for the truss, the rate, ``dalpha``, ``psi_a0`` and
        ``phase`` of the experiment are those of the grid).
    rate, dalpha, amplitude, phase : tuple of float
        The axes: rates per the template's time unit (truss: ``time_unit``; rod: per t*),
        imperfections δα̂, precursor amplitudes (truss: ``γ = ψ_A⁰/δα̂`` or ``ψ_A⁰``; rod: the
        pulse's body force in B/L³, or a target ``γ``, see :mod:`truss.sweeps._rod`) and phases
        in radians.
    amp_name : {"gamma", "psi_a0", "force"}
        The name of the amplitude axis.
    """

    model: str
    template: object
    rate: tuple
    dalpha: tuple
    amplitude: tuple
    phase: tuple
    amp_name: str

    def __post_init__(self):
        if self.model not in MODELS:
            raise ParameterError(f"model must be one of {MODELS} (got {self.model!r})")
        want = Experiment if self.model == "truss" else RodTemplate
        if not isinstance(self.template, want):
            raise ParameterError(f"a {self.model} sweep needs a {want.__name__} template")
        allowed = ("gamma", "psi_a0") if self.model == "truss" else ("force", "gamma")
        if self.amp_name not in allowed:
            raise ParameterError(
                f"the amplitude axis of a {self.model} sweep is one of {allowed} "
                f"(got {self.amp_name!r})"
            )
        for name in ("rate", "dalpha", "amplitude", "phase"):
            values = tuple(float(v) for v in getattr(self, name))
            if not values or not all(math.isfinite(v) for v in values):
                raise ParameterError(f"the {name} axis must be a non-empty list of finite numbers")
            object.__setattr__(self, name, values)

    # ------------------------------------------------------------------ grid
    @property
    def dims(self) -> tuple[str, str, str, str]:
        return grid_dims(self.amp_name)

    @property
    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The four axes as float arrays, in :attr:`dims` order."""
        return tuple(np.array(a) for a in (self.rate, self.dalpha, self.amplitude, self.phase))

    @property
    def shape(self) -> tuple[int, int, int, int]:
        return (len(self.rate), len(self.dalpha), len(self.amplitude), len(self.phase))

    @property
    def n_points(self) -> int:
        return int(np.prod(self.shape))

    # ------------------------------------------------------------------ identity
    def as_dict(self) -> dict:
        """The canonical JSON-able form (also stored in a sweep store's attributes)."""
        if self.model == "truss":
            template = self.template.as_dict()
            for key in _SWEPT:
                template.pop(key)
        else:
            template = self.template.as_dict()
        return {
            "schema": SCHEMA,
            "model": self.model,
            "template": template,
            "dims": list(self.dims),
            "axes": {
                "rate": list(self.rate),
                "dalpha": list(self.dalpha),
                self.amp_name: list(self.amplitude),
                "phase": list(self.phase),
            },
        }

    def canonical_text(self) -> str:
        """Sorted, compact JSON; floats are written with ``repr`` (exact round trip)."""
        return json.dumps(self.as_dict(), sort_keys=True, separators=(",", ":"), allow_nan=False)

    @property
    def digest(self) -> str:
        """SHA-256 of :meth:`canonical_text` (hex)."""
        return hashlib.sha256(self.canonical_text().encode()).hexdigest()


def differences(stored: dict, wanted: dict, prefix: str = "") -> list[str]:
    """Dotted names of the entries where two canonical definitions differ."""
    out = []
    for key in sorted(set(stored) | set(wanted)):
        a, b = stored.get(key, "<absent>"), wanted.get(key, "<absent>")
        name = f"{prefix}{key}"
        if isinstance(a, dict) and isinstance(b, dict):
            out += differences(a, b, name + ".")
        elif a != b:
            out.append(name)
    return out
