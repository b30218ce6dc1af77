"""Model only what a scene needs: the engine that picks, for one quantity, the cheapest rung of
the model ladder, method and tolerance meeting an accuracy target, runs it, checks it and
escalates.

The engine is pure: it imports no science package and knows no quantity by name. Its caller
describes the quantity (:class:`Quantity`: the rungs that can compute it and the parts of its
error model that are its own) and hands it a ``compute(attempt, subset)`` function; the engine
only reads the measured error models (:func:`load_error_models`, the data file
:data:`DATA_FILE`, written by the measurement layer: ``python -m truss.measurement refit``):

* the reduction error of the reduced rungs against the exact truss, ``C α²`` per quantity;
* the linear model's error against the quartic, ``C m^q`` in its own m = max|ψ_A|, with its
  validity range (m and rate);
* the integration error and cost of every path against its tolerance (work-precision rows).

The ladder (:data:`RUNGS`, cheapest first): ``closed-form`` → ``linear`` → ``quartic`` →
``exact`` → ``rod``. :func:`answer` runs one :class:`Request` through it and returns the
result with its :class:`Choice` (quantity, model, method, tolerance, error estimate, seconds,
reason). The quantities of the report sections are described in :mod:`truss.sections`.
"""

from ._error_models import DATA_FILE, MODEL_SAFETY, ErrorModels, MethodPlan, load_error_models
from ._fits import PowerLaw, fit_power_law
from ._ladder import OWN_SOLVERS, REDUCED_RUNGS, RUNGS, Quantity, next_rung, rung_index
from ._select import (
    INTEGRATION_SHARE,
    AccuracyNotMet,
    Attempt,
    Choice,
    Outcome,
    Request,
    answer,
    model_error,
)
from ._targets import ACCURACY_RANGE, Targets, targets_from_scene

__all__ = [
    "ACCURACY_RANGE",
    "DATA_FILE",
    "INTEGRATION_SHARE",
    "MODEL_SAFETY",
    "OWN_SOLVERS",
    "REDUCED_RUNGS",
    "RUNGS",
    "AccuracyNotMet",
    "Attempt",
    "Choice",
    "ErrorModels",
    "MethodPlan",
    "Outcome",
    "PowerLaw",
    "Quantity",
    "Request",
    "Targets",
    "answer",
    "fit_power_law",
    "load_error_models",
    "model_error",
    "next_rung",
    "rung_index",
    "targets_from_scene",
]
