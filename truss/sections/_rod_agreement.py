"""The truss rungs' error against the rod, from the calibrated validity map.

The map (``truss/rod/validity.json``, written by ``python -m truss.rod validity``) compares
each truss rung, calibrated to the rod, with the rod itself like for like over rate × δα̂ × γ
(:doc:`rod_validity`). The sections do not add this error to a truss estimate (the map covers
few scenarios and its disagreements are the model's, not a smooth law); it reports it, per
rung and quantity, so that a user can see where a truss answer stands for the arch.
"""

from __future__ import annotations

import functools

import numpy as np

from ..rod import load_validity

__all__ = ["rod_agreement"]


@functools.lru_cache(maxsize=1)
def _rows() -> tuple:
    return tuple(load_validity()["rows"])


def rod_agreement(model: str, quantity: str) -> dict:
    """How ``model`` (``linear``, ``quartic``, ``exact``) reproduces the rod's ``quantity``
    (``theta_max``, ``amplification``, ``growth``, ``mu_snap``) over the validity map.

    Returns
    -------
    dict
        ``scenarios`` (rows compared), ``within_10``, ``within_30`` (fractions) and
        ``median_rel_diff`` (of |truss − rod| / |rod|).
    """
    rel = np.array(
        [
            r["rel_diff"]
            for r in _rows()
            if r["model"] == model and r["quantity"] == quantity and r["rel_diff"] is not None
        ],
        dtype=float,
    )
    rel = np.abs(rel[np.isfinite(rel)])  # rel_diff is signed (truss - rod) / |rod|
    if rel.size == 0:
        return {"scenarios": 0, "within_10": None, "within_30": None, "median_rel_diff": None}
    return {
        "scenarios": int(rel.size),
        "within_10": float(np.mean(rel <= 0.1)),
        "within_30": float(np.mean(rel <= 0.3)),
        "median_rel_diff": float(np.median(rel)),
    }
