"""The sections of the main job (``vmtruss run``): one protocol, one registry.

A section (:class:`Section`) validates its scene table once, when the scene is loaded, then
computes its study in a :class:`Context` (the scene's truss and accuracy targets), asking the
engine (:mod:`truss.engine`) for each of its quantities (:data:`QUANTITIES`); the report layer
(:mod:`truss.report`) renders the study it returns.

:data:`SECTIONS` lists them in report order:

``statics``
    The critical points of the truss at the scene's α (:class:`StaticsStudy`).
``dynamics``
    Statics, the critical rate per protocol and against μ0, the amplification curves
    (:class:`DynamicsStudy`).
``asymptotics``
    The critical parabolic-cylinder equation and its comparison with the truss
    (:class:`AsymptoticsStudy`).
``rod``
    The discrete-elastic-rod arch and the truss-versus-rod check (:class:`RodStudy`).

A new section is one module here with its ``SECTION`` and one entry in :data:`SECTIONS` (and
its renderer in :mod:`truss.report`).
"""

from ._asymptotics import SECTION as _ASYMPTOTICS
from ._asymptotics import AsymptoticsStudy, GammaScan, LocalComparison, Solutions, TauIScan
from ._base import Context, Section
from ._dynamics import SECTION as _DYNAMICS
from ._dynamics import AmplificationCurve, CriticalScan, DynamicsStudy, critical_rate_answer
from ._quantities import (
    AMPLIFICATION,
    CRITICAL_EQUATION,
    CRITICAL_POINTS,
    CRITICAL_RATE,
    QUANTITIES,
    ROD_CHECK,
)
from ._rod import SECTION as _ROD
from ._rod import RodStudy
from ._rod_agreement import rod_agreement
from ._statics import SECTION as _STATICS
from ._statics import StaticsStudy, critical_points_outcome

#: The sections, in report order, by name.
SECTIONS: dict[str, Section] = {s.name: s for s in (_STATICS, _DYNAMICS, _ASYMPTOTICS, _ROD)}

__all__ = [
    "AMPLIFICATION",
    "CRITICAL_EQUATION",
    "CRITICAL_POINTS",
    "CRITICAL_RATE",
    "QUANTITIES",
    "ROD_CHECK",
    "SECTIONS",
    "AmplificationCurve",
    "AsymptoticsStudy",
    "Context",
    "CriticalScan",
    "DynamicsStudy",
    "GammaScan",
    "LocalComparison",
    "RodStudy",
    "Section",
    "Solutions",
    "StaticsStudy",
    "TauIScan",
    "critical_points_outcome",
    "critical_rate_answer",
    "rod_agreement",
]
