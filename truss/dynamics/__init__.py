"""Unloading experiments of the truss: protocols, reference integration, the critical rate.

Rates and times state their unit: ``time_unit="t_osc"`` (default) is the paper's time
``t̃ = t̂ / t_osc`` (``t_osc = 9.477`` natural time units unless given), ``"natural"`` is
``t̂ = α √(k/m) t``. The protocols, windows and the snap instant are defined in
:mod:`truss.dynamics._protocols`.

One :class:`Experiment` describes an unloading experiment (truss, start, imperfection,
precursor, window, numerical settings); :func:`simulate`, :func:`critical_rate`,
:func:`phase_envelope`, :func:`min_f` and :func:`initial_state` accept one, or build one from
their keywords. The compiled core runs experiments too: :func:`run_fast` (one) and
:func:`run_fast_batch` (many, on several threads, as :mod:`truss.sweeps` and the critical rate's
scan use it); their results are in natural time.
"""

from ._critical import (
    CRITICAL_DEFAULTS,
    CRITICAL_RATE_METHOD,
    CriticalRate,
    critical_rate,
    min_f,
)
from ._experiment import INTEGRATORS, METHODS, TIME_UNITS, Experiment, as_experiment
from ._fast import FAST_MODELS, available_models, run_fast, run_fast_batch
from ._protocols import DEFAULT_WINDOW, PROTOCOLS, WINDOWS, mu_of_t, mudot_of_t
from ._simulate import PhaseEnvelope, SimulationResult, initial_state, phase_envelope, simulate

__all__ = [
    "CRITICAL_DEFAULTS",
    "CRITICAL_RATE_METHOD",
    "DEFAULT_WINDOW",
    "FAST_MODELS",
    "INTEGRATORS",
    "METHODS",
    "PROTOCOLS",
    "TIME_UNITS",
    "WINDOWS",
    "CriticalRate",
    "Experiment",
    "PhaseEnvelope",
    "SimulationResult",
    "as_experiment",
    "available_models",
    "critical_rate",
    "initial_state",
    "min_f",
    "mu_of_t",
    "mudot_of_t",
    "phase_envelope",
    "run_fast",
    "run_fast_batch",
    "simulate",
]
