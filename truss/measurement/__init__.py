"""Offline measurement of the engine's error models: the layer above :mod:`truss.engine`.

The engine (:mod:`truss.engine`) only reads measured data; this package measures it, on the
science packages:

* the reduction error of the reduced rungs against the exact truss, ``C α^q`` per quantity,
  and the linear model's error against the quartic, ``C m^q`` in its own m = max|ψ_A|
  (:func:`measure_model_errors`);
* the integration error and cost of every path against its tolerance
  (:func:`measure_work_precision`, also printed by ``vmtruss bench``).

``python -m truss.measurement refit [--quick]`` runs both and rewrites the engine's data file
(:data:`truss.engine.DATA_FILE`) with provenance (:func:`write_error_models`).
"""

from ._model_errors import measure_model_errors
from ._refit import write_error_models
from ._workprecision import PATHS, REFERENCE_EXPERIMENT, Row
from ._workprecision import measure as measure_work_precision

__all__ = [
    "PATHS",
    "REFERENCE_EXPERIMENT",
    "Row",
    "measure_model_errors",
    "measure_work_precision",
    "write_error_models",
]
