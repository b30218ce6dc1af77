"""The shipped validity map ``truss/rod/validity.json``: writing and reading it.

Schema (``"schema": "vmtruss.rod.validity/1"``)::

    {
      "schema": "vmtruss.rod.validity/1",
      "command": "python -m truss.rod validity",     # regenerates the file
      "provenance": {"vmtruss_version", "git_commit", "date", "python", "numpy", "scipy",
                     ..., "elapsed_s"},             # truss.files.provenance() + seconds
      "grid": {"alpha", "extensibility", "n_nodes", "rates", "dalphas", "gammas", "models",
               "n_phase", "mu0", "dt_t_star_paper", "time_unit_mode"},
      "calibration": {...},                           # Calibration.as_dict()
      "settings": {...}, "definitions": {...},        # of validity_map
      "rows": [{"rate", "dalpha", "gamma", "gamma_measured", "model", "quantity", "rod",
                "rod_error", "rod_error_is_lower_bound", "truss", "truss_error",
                "mu_of_truss_max", "rel_diff", "graded_diff", "grade_scale", "grade", "kind",
                "kind_rod", "kind_truss", "t_max_rod", "t_max_truss", "reason",
                "resolved"}, ...],
      "skipped": [{"rate", "dalpha", "gamma", "reason"}, ...],
      "grades": [{"model", "quantity", "10%", "30%", "fail", "not graded"}, ...]
    }

Rates are per period of the calibration's mode (``time_unit_mode``) in both models; ``rod`` and
``truss`` are in the quantity's own unit (θ_max in rad; 𝒜, G, μ_snap dimensionless).
"""

from __future__ import annotations

import json
import pathlib
import time

from ..files import atomic_write_text, provenance
from ._calibration import calibrate
from ._check import _clean
from ._validity import grade_table, validity_map

__all__ = ["DEFAULT_PATH", "SCHEMA", "SHIPPED_GRID", "load_validity", "write_validity"]

DEFAULT_PATH = pathlib.Path(__file__).with_name("validity.json")
SCHEMA = "vmtruss.rod.validity/1"
#: The grid of the shipped file (a few minutes on one core).
SHIPPED_GRID = {
    "alpha": 0.1,
    "extensibility": 1e-7,
    "n_nodes": 61,
    "rates": [0.02, 0.05, 0.1, 0.25, 0.5, 1.0],
    "dalphas": [0.001, 0.01, 0.1],
    "gammas": [0.0, 1.0, 5.0],
    "models": ["linear", "quartic", "exact"],
    "n_phase": 3,
    "mu0": 0.35,
    "dt_t_star_paper": 0.005,
    "time_unit_mode": "antisymmetric",
}


def compute_validity(grid: dict | None = None) -> dict:
    """The file's content for ``grid`` (default :data:`SHIPPED_GRID`)."""
    g = {**SHIPPED_GRID, **(grid or {})}
    t0 = time.perf_counter()
    cal = calibrate(
        g["alpha"],
        extensibility=g["extensibility"],
        n_nodes=g["n_nodes"],
        mu0=g["mu0"],
        time_unit_mode=g["time_unit_mode"],
    )
    vm = validity_map(
        cal,
        rates=g["rates"],
        dalphas=g["dalphas"],
        gammas=g["gammas"],
        models=g["models"],
        n_nodes=g["n_nodes"],
        dt=g["dt_t_star_paper"],
        mu0=g["mu0"],
        n_phase=g["n_phase"],
    )
    return {
        "schema": SCHEMA,
        "command": "python -m truss.rod validity",
        "provenance": {**provenance(), "elapsed_s": round(time.perf_counter() - t0, 1)},
        "grid": g,
        "calibration": cal.as_dict(),
        "settings": vm["settings"],
        "definitions": vm["definitions"],
        "rows": vm["rows"],
        "skipped": vm["skipped"],
        "grades": grade_table(vm["rows"]),
    }


def write_validity(path=DEFAULT_PATH, grid: dict | None = None) -> pathlib.Path:
    """Compute the map and write it atomically (:func:`truss.files.atomic_write_text`: an
    interruption leaves the previous file intact)."""
    path = pathlib.Path(path)
    data = _clean(compute_validity(grid))
    return atomic_write_text(path, json.dumps(data, indent=1, allow_nan=False) + "\n")


def load_validity(path=DEFAULT_PATH) -> dict:
    """Read a validity file (ValueError if its schema is not :data:`SCHEMA`)."""
    data = json.loads(pathlib.Path(path).read_text())
    if data.get("schema") != SCHEMA:
        raise ValueError(f"{path}: not a {SCHEMA} file (schema {data.get('schema')!r})")
    return data
