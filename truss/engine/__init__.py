"""Model only what a scene needs: the model ladder, measured error models, and the engine that
picks the cheapest rung, method and tolerance meeting an accuracy target.

The ladder (:data:`RUNGS`, cheapest first): ``closed-form`` → ``linear`` → ``quartic`` →
``exact`` → ``rod``. Each rung's error against the next one up is *measured*
(:func:`load_error_models`, data written by ``python -m truss.engine refit``):

* the reduction error of the reduced models against the exact truss, ``C α²`` per quantity;
* the linear model's error against the quartic, ``C m^q`` in its own m = max|ψ_A|, with its
  validity range (m and rate);
* the integration error and cost of every path against its tolerance (work-precision rows,
  :func:`measure_work_precision`, also printed by ``vmtruss bench``).

:func:`answer` runs one :class:`Request` through the ladder and returns the result with its
:class:`Choice` (quantity, model, method, tolerance, error estimate, seconds, reason); report
sections use it for each quantity they compute, and ``vmtruss run`` lists every choice in
``summary.json`` and ``report.md``.
"""

from ._error_models import DATA_FILE, MODEL_SAFETY, ErrorModels, MethodPlan, load_error_models
from ._fits import PowerLaw, fit_power_law
from ._ladder import QUANTITIES, RUNGS, Quantity, next_rung, rung_index
from ._rod_comparison import rod_agreement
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
from ._workprecision import PATHS, REFERENCE_EXPERIMENT, Row
from ._workprecision import measure as measure_work_precision

__all__ = [
    "ACCURACY_RANGE",
    "Targets",
    "targets_from_scene",
    "DATA_FILE",
    "INTEGRATION_SHARE",
    "MODEL_SAFETY",
    "PATHS",
    "QUANTITIES",
    "REFERENCE_EXPERIMENT",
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
    "Row",
    "answer",
    "fit_power_law",
    "load_error_models",
    "measure_work_precision",
    "model_error",
    "next_rung",
    "rod_agreement",
    "rung_index",
]
