"""``refit``: measure the error models and work-precision rows and write the engine's data file
(atomically, with provenance)."""

from __future__ import annotations

import json
import pathlib

from ..constants import BETA, L0C
from ..engine import DATA_FILE
from ..files import atomic_write_text, provenance
from ._model_errors import measure_model_errors
from ._workprecision import measure

__all__ = ["write_error_models"]


def write_error_models(*, quick: bool = False, out=None, log=None) -> pathlib.Path:
    """Measure the error models and the work-precision rows and write them as JSON."""

    def progress(row):
        if log is not None:
            print(
                f"{row.path:24s} {row.model:8s} tol={row.tolerance:8.1e} "
                f"error={row.error:8.1e} seconds={row.seconds:8.2e}",
                file=log,
                flush=True,
            )

    data = {
        "generator": "python -m truss.measurement refit" + (" --quick" if quick else ""),
        "provenance": provenance(),
        "truss": {"beta": BETA, "l0c": L0C},
        **measure_model_errors(BETA, L0C),
        "work_precision": [r.as_dict() for r in measure(quick=quick, progress=progress)],
    }
    out = pathlib.Path(out) if out else DATA_FILE
    out.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(out, json.dumps(data, indent=1, allow_nan=False) + "\n")
