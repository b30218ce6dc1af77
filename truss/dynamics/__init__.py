"""Unloading experiments of the truss: protocols, reference integration, the critical rate.

Rates and times state their unit: ``time_unit="t_osc"`` (default) is the paper's time
``t̃ = t̂ / t_osc`` (``t_osc = 9.477`` natural time units unless given), ``"natural"`` is
``t̂ = α √(k/m) t``. The protocols, windows and the snap instant are defined in
:mod:`truss.dynamics._protocols`.
"""

from ._critical import CriticalRate, critical_rate
from ._protocols import PROTOCOLS, WINDOWS, mu_of_t, mudot_of_t
from ._report import validate_scene_section, write_report_section
from ._setup import TIME_UNITS
from ._simulate import PhaseEnvelope, SimulationResult, initial_state, phase_envelope, simulate

__all__ = [
    "PROTOCOLS",
    "TIME_UNITS",
    "WINDOWS",
    "CriticalRate",
    "PhaseEnvelope",
    "SimulationResult",
    "critical_rate",
    "initial_state",
    "mu_of_t",
    "mudot_of_t",
    "phase_envelope",
    "simulate",
    "validate_scene_section",
    "write_report_section",
]
