"""Measure the error model of each rung against the next one up.

* **Reduction error** (``closed-form``/``quartic`` against ``exact``): the relative difference
  of each quantity between the reduced model (the α → 0 limit) and the exact truss at clamp
  angles α, fitted as ``C α**q`` (the expansion predicts q = 2).
* **Linearisation error** (``linear`` against ``quartic``): the relative difference of
  max|ψ_A| over a grid of rates, imperfections and precursor amplitudes, fitted as
  ``C m**q`` in the linear model's own m = max|ψ_A| (what the engine knows after a linear run),
  over the rates where the linear model is used (``LINEAR_RATE_MAX``).

Each fit is a :class:`~truss.engine.PowerLaw` envelope of the measured points.
"""

from __future__ import annotations

import numpy as np

from .. import statics
from ..dynamics import Experiment, simulate
from ..engine import fit_power_law

__all__ = ["ALPHAS", "LINEAR_RATE_MAX", "LINEAR_M_MAX", "measure_model_errors"]

#: Clamp angles (radians) of the reduction-error fits.
ALPHAS = (0.025, 0.05, 0.1, 0.2)

#: Rates (per t_osc) above which the linear model is not used: near 1.9 per t_osc the snap
#: moves to the next oscillation (a jump of max|ψ_A| with the rate), at slightly different
#: rates in the linear and quartic models, so there no smooth error model holds.
LINEAR_RATE_MAX = 1.0

#: Largest max|ψ_A| of the linear model's range: beyond it the measured error exceeds 10 %.
LINEAR_M_MAX = 0.1

#: Largest relative reduction error fitted: where the reduced model is off by more, it is no
#: longer a small-α correction of the exact truss (measured: max|ψ_A| is 18x off at α = 0.2).
REDUCTION_ERR_MAX = 0.3

#: Experiments of the max|ψ_A| fits (rates per t_osc, adiabatic start, first stroke).
_REDUCTION_CASES = (
    {"rate": 0.05, "dalpha": 1e-3, "psi_a0": 1e-3},
    {"rate": 0.2, "dalpha": 1e-3, "psi_a0": 0.0},
    {"rate": 0.5, "dalpha": 1e-3, "psi_a0": 1e-2},
    {"rate": 2.0, "dalpha": 1e-3, "psi_a0": 1e-3},
)

#: Fastest rate (per t_osc) of the reduction-error cases: faster, the snap comes at large
#: negative mu and the exact truss and the expansion part ways (measured: at 5 per t_osc the
#: relative difference is 16 to 370 alpha^2 and not monotonic in alpha, against 0.05 alpha^2 at
#: 1 and 2 per t_osc), so neither the reduction law nor the exact truss's start is validated
#: there.
REDUCTION_RATE_MAX = max(c["rate"] for c in _REDUCTION_CASES)


def _critical_points_exact(alpha: float, beta: float, l0c: float) -> dict:
    e = statics.exact_critical_points(alpha, beta=beta, l0c=l0c)
    return {"mu_c": e.mu_c, "mu_star": e.mu_star, "t_osc": e.t_osc}


def _max_abs_psi_a(model: str, alpha, case: dict, beta: float, l0c: float) -> float:
    """max|ψ_A| of one adiabatic-start experiment on the compiled core at rtol 1e-11."""
    exp = Experiment(
        **case,
        model=model,
        alpha=alpha,
        protocol="adiabatic",
        method="fast",
        beta=beta,
        l0c=l0c,
        error_estimate=False,
        rtol=1e-11,
        atol=1e-14,
    )
    return simulate(exp).max_abs_psi_a


def _reduction(beta: float, l0c: float) -> dict:
    cp = statics.critical_points(beta=beta, l0c=l0c)
    reduced = {"mu_c": cp.mu_c, "mu_star": cp.mu_star, "t_osc": cp.t_osc}
    points = {k: [] for k in reduced}
    points["amplification"] = []
    points["critical_rate"] = []
    gap = reduced["mu_c"] - reduced["mu_star"]
    for alpha in ALPHAS:
        exact = _critical_points_exact(alpha, beta, l0c)
        for k, v in reduced.items():
            points[k].append((alpha, abs(exact[k] - v) / abs(v)))
        # the critical rate has no exact-truss solver: its reduction error is bounded by that
        # of the unstable interval mu_c - mu_star it is set by (a proxy, stated as such)
        points["critical_rate"].append((alpha, abs((exact["mu_c"] - exact["mu_star"]) - gap) / gap))
        worst = 0.0
        for case in _REDUCTION_CASES:
            q = _max_abs_psi_a("quartic", None, case, beta, l0c)
            e = _max_abs_psi_a("exact", alpha, case, beta, l0c)
            worst = max(worst, abs(e - q) / abs(q))
        points["amplification"].append((alpha, worst))
    laws = {}
    for k, pts in points.items():
        a, err = np.array(pts).T
        usable = err <= REDUCTION_ERR_MAX  # beyond it the reduced model is not a correction
        law = fit_power_law(a[usable], err[usable], "alpha")
        laws[k] = {"law": law.as_dict(), "points": [list(map(float, p)) for p in pts]}
    laws["amplification"]["rate_max"] = REDUCTION_RATE_MAX
    return laws


def _linearisation(beta: float, l0c: float) -> dict:

    pts = []
    for dalpha in (1e-4, 1e-3, 1e-2):
        for gamma in (0.0, 1.0, 10.0):
            for rate in np.geomspace(0.003, LINEAR_RATE_MAX, 14):
                case = {"rate": float(rate), "dalpha": dalpha, "psi_a0": gamma * dalpha}
                lin = _max_abs_psi_a("linear", None, case, beta, l0c)
                quart = _max_abs_psi_a("quartic", None, case, beta, l0c)
                pts.append((lin, abs(lin - quart) / abs(quart), float(rate), dalpha, gamma))
    arr = np.array(pts)
    usable = arr[:, 0] <= LINEAR_M_MAX
    law = fit_power_law(arr[usable, 0], arr[usable, 1], "max_abs_psi_a", floor=1e-9)
    return {
        "law": law.as_dict(),
        "m_max": LINEAR_M_MAX,
        "rate_max": LINEAR_RATE_MAX,
        "points": [list(map(float, p)) for p in pts],
    }


def measure_model_errors(beta: float, l0c: float) -> dict:
    """The measured error models at (β, L0C): ``{"reduction": ..., "linear": ...}``."""
    return {"reduction": _reduction(beta, l0c), "linear": _linearisation(beta, l0c)}
