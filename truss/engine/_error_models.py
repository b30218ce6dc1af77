"""The error model of each rung, read from the measured data shipped with the package.

The data file ``truss/engine/data/error_models.json`` is written by
``python -m truss.measurement refit`` (see :mod:`truss.measurement._model_errors` and
:mod:`truss.measurement._workprecision`): the reduction and linearisation errors at the paper's
truss
(β = 0.110, L0C = 0.655) and the work-precision rows of every integration path. Its provenance
(toolkit version, date, machine) is kept in the file.
"""

from __future__ import annotations

import functools
import json
import math
import pathlib
from dataclasses import dataclass

import numpy as np

from ._fits import PowerLaw, fit_power_law

__all__ = ["ErrorModels", "load_error_models", "DATA_FILE", "MethodPlan", "MODEL_SAFETY"]

#: Safety factor on the model-error envelopes: an envelope touches its worst fitted point, and
#: a law is applied between and slightly beyond the points it was fitted on.
MODEL_SAFETY = 2.0

DATA_FILE = pathlib.Path(__file__).resolve().parent / "data" / "error_models.json"

#: Integration paths per method of an experiment: ``fast`` is the compiled core, ``reference``
#: SciPy's solve_ivp with the named integrator.
_PATH_METHODS = {
    "compiled-DOP853": ("fast", None),
    "scipy-RK45": ("reference", "RK45"),
    "scipy-DOP853": ("reference", "DOP853"),
    "scipy-LSODA": ("reference", "LSODA"),
    "scipy-Radau": ("reference", "Radau"),
}


@dataclass(frozen=True)
class MethodPlan:
    """An integration path and tolerance chosen for a target.

    Attributes
    ----------
    path : str
        Work-precision path (``compiled-DOP853``, ``scipy-RK45``, ...).
    method, integrator : str
        The experiment's ``method`` and ``integrator``.
    rtol : float
        The relative tolerance.
    predicted_error, predicted_seconds : float
        The fitted error bound and time per run at ``rtol``.
    """

    path: str
    method: str
    integrator: str | None
    rtol: float
    predicted_error: float
    predicted_seconds: float


@dataclass(frozen=True)
class ErrorModels:
    """Measured error models and work-precision data.

    Attributes
    ----------
    reduction : dict of str to PowerLaw
        Relative reduction error against the exact truss, in α (radians), per quantity key
        (``mu_c``, ``mu_star``, ``t_osc``, ``amplification``, ``critical_rate``).
    reduction_rate_max : float
        The fastest rate (per t_osc) at which the reduction error of max|ψ_A| was measured:
        beyond it, at finite α, neither the reduced models' error nor the exact truss is
        validated.
    linear : PowerLaw
        Relative error of the linear model's max|ψ_A| against the quartic's, in its own
        max|ψ_A|; valid for max|ψ_A| <= ``linear_m_max`` and rates <= ``linear_rate_max``.
    integration : dict of (str, str) to PowerLaw
        Relative integration error against ``rtol``, per (path, model).
    cost : dict of (str, str) to PowerLaw
        Seconds per run against ``rtol``, per (path, model).
    rows : tuple of dict
        The work-precision rows the integration laws were fitted on.
    provenance : dict
    """

    reduction: dict
    reduction_rate_max: float
    linear: PowerLaw
    linear_m_max: float
    linear_rate_max: float
    integration: dict
    cost: dict
    rows: tuple
    provenance: dict

    # -- model errors ------------------------------------------------------------------------
    def reduction_error(self, keys: tuple[str, ...], alpha: float | None) -> float:
        """Bound on the relative reduction error of the laws ``keys`` at clamp angle ``alpha``.

        0 for ``alpha=None`` (the α → 0 limit the reduced models describe exactly); ``inf``
        beyond the largest α the law was measured at (outside the reduced model's measured
        range).
        """
        if alpha is None:
            return 0.0
        worst = 0.0
        for key in keys:
            law = self.reduction[key]
            if alpha > law.x_max * (1 + 1e-9):
                return math.inf
            worst = max(worst, MODEL_SAFETY * float(law(alpha)))
        return worst

    def reduction_alpha_max(self, keys: tuple[str, ...]) -> float:
        """The largest α (radians) at which the reduction laws ``keys`` are measured."""
        return min((self.reduction[k].x_max for k in keys), default=math.inf)

    def linear_error(self, m, rate) -> np.ndarray:
        """Bound on the relative error of the linear model's max|ψ_A| (``m``) at ``rate`` (per
        t_osc); ``inf`` outside the linear model's range."""
        m = np.abs(np.asarray(m, dtype=float))
        rate = np.broadcast_to(np.asarray(rate, dtype=float), m.shape)
        out = MODEL_SAFETY * self.linear(np.maximum(m, self.linear.x_min))
        bad = (m > self.linear_m_max) | (rate > self.linear_rate_max) | ~np.isfinite(m)
        return np.where(bad, np.inf, out)

    # -- integration -------------------------------------------------------------------------
    def plan_integration(
        self,
        model: str,
        error: float | None,
        *,
        paths=None,
        default_rtol: float = 1e-9,
        rtol_max: float = 1e-4,
    ) -> MethodPlan:
        """The cheapest path and tolerance whose fitted integration error is <= ``error``.

        ``error=None`` (no target) takes ``default_rtol`` on the cheapest path. The model's own
        rows are used, or the linear model's where a model was not measured.
        """
        best = None
        for path in paths or _PATH_METHODS:
            key = (path, model) if (path, model) in self.integration else (path, "linear")
            if key not in self.integration:
                continue
            law, cost = self.integration[key], self.cost[key]
            if error is None:
                rtol = default_rtol
            else:
                rtol = min(law.inverse(error), rtol_max)
                if rtol < law.x_min / 10:  # beyond what the path was measured to reach
                    continue
                rtol = max(rtol, 1e-13)
            sec = float(cost(rtol))
            plan = MethodPlan(path, *_PATH_METHODS[path], rtol, float(law(rtol)), sec)
            if best is None or plan.predicted_seconds < best.predicted_seconds:
                best = plan
        if best is None:
            raise ValueError(f"no integration path reaches a relative error of {error:g}")
        return best


def _integration_laws(rows):
    laws, costs = {}, {}
    keys = {(r["path"], r["model"]) for r in rows if r["path"] in _PATH_METHODS}
    for key in sorted(keys):
        sel = [r for r in rows if (r["path"], r["model"]) == key]
        tol = np.array([r["tolerance"] for r in sel])
        err = np.array([r["error"] for r in sel])
        sec = np.array([r["seconds"] for r in sel])
        try:
            laws[key] = fit_power_law(tol, err, "rtol", floor=1e-14)
        except ValueError:  # every point at round-off: bound by the round-off level
            laws[key] = fit_power_law(tol, np.maximum(err, 1e-14), "rtol", order=0.0)
        costs[key] = fit_power_law(tol, sec, "rtol")
    return laws, costs


@functools.lru_cache(maxsize=4)
def load_error_models(path: str | None = None) -> ErrorModels:
    """Read the measured error models (default: the file shipped with the package)."""
    data = json.loads(pathlib.Path(path or DATA_FILE).read_text(encoding="utf-8"))
    reduction = {k: PowerLaw.from_dict(v["law"]) for k, v in data["reduction"].items()}
    lin = data["linear"]
    rows = tuple(data["work_precision"])
    laws, costs = _integration_laws(rows)
    return ErrorModels(
        reduction=reduction,
        reduction_rate_max=float(data["reduction"]["amplification"].get("rate_max", 0.5)),
        linear=PowerLaw.from_dict(lin["law"]),
        linear_m_max=float(lin["m_max"]),
        linear_rate_max=float(lin["rate_max"]),
        integration=laws,
        cost=costs,
        rows=rows,
        provenance=data.get("provenance", {}),
    )
