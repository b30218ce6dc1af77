"""The statics section of the run report: the critical points at the scene's α."""

from __future__ import annotations

from . import tables

__all__ = ["write_report_section"]


def write_report_section(study, outdir) -> dict:
    """Write ``statics.csv`` and return the section's summary."""
    rows = [
        {"quantity": "mu_c", "value": study.values["mu_c"], "unit": "dimensionless"},
        {"quantity": "mu_star", "value": study.values["mu_star"], "unit": "dimensionless"},
        {"quantity": "t_osc", "value": study.values["t_osc"], "unit": "natural time"},
    ]
    name = tables.write_records(outdir / "statics.csv", rows)
    return {
        "alpha": study.alpha,
        "model": study.choices[0].model,
        **{k: float(v) for k, v in study.values.items()},
        "files": [name] if name else [],
    }
