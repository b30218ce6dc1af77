"""The engine: for one requested quantity, the cheapest rung, method and tolerance that meet an
accuracy target, run, checked and escalated.

The caller (a report section) describes its quantity with a :class:`Request` and provides a
``compute(attempt, subset)`` function that runs one :class:`Attempt` (model rung, method,
tolerance) and returns an :class:`Outcome`: the values of the quantity at each of its points,
their integration-error estimates and the indicators the error models need (e.g. the linear
model's max|ψ_A| and the rate). :func:`answer` then

1. walks up the quantity's rungs, skipping a rung whose measured error model already exceeds
   the target at the scene's α (the reduction error ``C α²``);
2. chooses the cheapest integration path and tolerance from the measured work-precision data
   for the share of the target left to integration (:data:`INTEGRATION_SHARE`);
3. runs it and adds the a-posteriori estimates: integration (the run's own estimate, from a
   hundredfold tighter run) plus model error (the error model of the rung, evaluated on the
   run's indicators);
4. accepts the rung if the estimate meets the target — after, if the scene asks for it, a
   verification of a sample of points against the next rung up; escalates otherwise;
5. fails with :class:`AccuracyNotMet`, naming the quantity and the target, if no rung meets it.

Every decision is recorded in the returned :class:`Choice` (``reason``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..validation import ParameterError
from ._error_models import ErrorModels, load_error_models
from ._ladder import REDUCED_RUNGS, Quantity, next_rung

__all__ = [
    "AccuracyNotMet",
    "Attempt",
    "Choice",
    "INTEGRATION_SHARE",
    "Outcome",
    "Request",
    "answer",
    "model_error",
]

#: Share of the accuracy target given to the integration error when choosing the tolerance
#: (the rest is left to the model error).
INTEGRATION_SHARE = 0.1

#: Points verified against the next rung up (spread over the quantity's points).
VERIFY_POINTS = 3


class AccuracyNotMet(ParameterError):
    """No rung of the ladder meets a quantity's accuracy target (or its validity limits)."""


@dataclass(frozen=True)
class Request:
    """One quantity a scene asks for.

    Attributes
    ----------
    quantity : Quantity
        What is asked for: its rungs and the parts of its error model that are its own.
    target : float or None
        Relative accuracy target; None: no target (the scene's settings are used as given).
    alpha : float or None
        The clamp angle α (radians) of the arch; None: the α → 0 limit.
    verify : bool
        Check the chosen rung on a sample of points against the next rung up.
    model, method, rtol : str, str, float or None
        Settings fixed by the scene (None: the engine chooses).
    default_rtol : float
        The tolerance used when there is no target and the scene fixes none.
    rtol_max : float
        The loosest tolerance the quantity's solver accepts.
    paths : tuple of str or None
        Integration paths the quantity can use (None: all).
    method_label : str or None
        How the quantity's solver combines paths, shown as the choice's ``method`` (e.g. the
        critical rate: roots on the compiled core, the trajectory at the root on SciPy).
    """

    quantity: Quantity
    target: float | None = None
    alpha: float | None = None
    verify: bool = False
    model: str | None = None
    method: str | None = None
    rtol: float | None = None
    default_rtol: float = 1e-9
    rtol_max: float = 1e-4
    paths: tuple | None = None
    method_label: str | None = None

    @property
    def rungs(self) -> tuple[str, ...]:
        rungs = self.quantity.rungs
        if self.alpha is None:  # the exact truss needs a finite clamp angle
            rungs = tuple(r for r in rungs if r != "exact")
        if self.model is not None:
            rungs = tuple(r for r in rungs if r == self.model)
        return rungs


@dataclass(frozen=True)
class Attempt:
    """A rung, integration method and tolerance to compute a quantity with.

    Attributes
    ----------
    model : str
        The rung (``closed-form``, ``linear``, ``quartic``, ``exact``, ``rod``).
    method : str
        ``fast`` (compiled core), ``reference`` (SciPy), or the rung's own (``closed-form``,
        ``continuation``, ``newmark``).
    integrator : str or None
        SciPy's integrator of the reference method.
    rtol : float or None
        Relative tolerance (None for rungs without one).
    alpha : float or None
        Clamp angle of the exact truss (radians).
    """

    model: str
    method: str
    integrator: str | None
    rtol: float | None
    alpha: float | None


@dataclass(frozen=True)
class Outcome:
    """What one attempt computed.

    Attributes
    ----------
    values : ndarray
        The quantity at each of its points (the relative errors refer to these).
    integration_error : ndarray
        Absolute a-posteriori integration (or solver) error estimate per point.
    indicators : dict of str to ndarray
        Per-point inputs of the error models (``max_abs_psi_a``, ``rate``).
    payload : object
        The section's own result (returned untouched).
    """

    values: np.ndarray
    integration_error: np.ndarray
    indicators: dict = field(default_factory=dict)
    payload: object = None


@dataclass(frozen=True)
class Choice:
    """How one quantity was obtained (a row of ``choices`` in ``summary.json``).

    Attributes
    ----------
    quantity, model, method : str
    tolerance : float or None
        The relative tolerance of the integration (None without one).
    error_estimate : float
        The relative error estimate of the quantity (largest over its points): integration
        plus model error against the next rung up.
    seconds : float
        Wall time of the chosen attempt (and its verification).
    reason : str
        Why this rung, method and tolerance; the rungs tried and why they were left.
    target : float or None
    meets_target : bool or None
        Whether ``error_estimate <= target`` (None without a target).
    model_error, integration_error : float
        The two parts of ``error_estimate``.
    verification : dict or None
        ``{"against", "points", "max_difference", "allowed", "passed"}`` when verified.
    """

    quantity: str
    model: str
    method: str
    tolerance: float | None
    error_estimate: float
    seconds: float
    reason: str
    target: float | None = None
    meets_target: bool | None = None
    model_error: float = 0.0
    integration_error: float = 0.0
    verification: dict | None = None

    def as_dict(self) -> dict:
        """JSON-able fields; a non-finite estimate (outside every error model) becomes None."""
        out = {k: getattr(self, k) for k in self.__dataclass_fields__}
        for key in ("error_estimate", "model_error", "integration_error"):
            if not math.isfinite(out[key]):
                out[key] = None
        return out


def _relative(outcome: Outcome) -> np.ndarray:
    v = np.abs(np.asarray(outcome.values, dtype=float))
    e = np.abs(np.asarray(outcome.integration_error, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(v > 0, e / v, np.where(e > 0, np.inf, 0.0))


def model_error(request: Request, rung: str, outcome: Outcome | None, models: ErrorModels):
    """Relative model error per point of ``rung`` against the next rung up (scalar before a
    run, when ``outcome`` is None): the measured reduction error on the reduced rungs, plus
    the quantity's own a-posteriori part (:attr:`Quantity.a_posteriori`)."""
    q = request.quantity
    red = models.reduction_error(q.reduction_keys, request.alpha) if rung in REDUCED_RUNGS else 0.0
    if outcome is None:
        return red
    red = np.full(np.shape(outcome.values), red, dtype=float)
    return red + q.a_posteriori(rung, request, outcome, models)


def _attempt(request: Request, rung: str, models: ErrorModels, room: float | None):
    """The attempt on ``rung`` and the reason for its method and tolerance."""
    own = request.quantity.solver(rung)
    if own is not None:
        method, why = own, f"the rung's own solver ({own})"
        if request.quantity.precisions:
            method, why = _precise_enough(request, room)
        return Attempt(rung, method, None, request.rtol, request.alpha), why
    alpha = request.alpha if rung == "exact" else None
    if request.rtol is not None or request.method is not None or room is None:
        rtol = request.rtol if request.rtol is not None else request.default_rtol
        method = request.method or "fast"
        if request.rtol is not None or request.method is not None:
            why = "method and rtol set by the scene"
        else:
            why = f"default method and rtol {rtol:g} (no accuracy target)"
        return Attempt(rung, method, None, rtol, alpha), why
    plan = models.plan_integration(
        rung, INTEGRATION_SHARE * room, paths=request.paths, rtol_max=request.rtol_max
    )
    why = (
        f"{plan.path} at rtol={plan.rtol:.2g}: the cheapest measured path whose fitted "
        f"integration error ({plan.predicted_error:.2g}) is within {INTEGRATION_SHARE:g} of the "
        f"room left by the model error ({room:.2g}); predicted {plan.predicted_seconds:.2g} s "
        "per run"
    )
    return Attempt(rung, plan.method, plan.integrator, plan.rtol, alpha), why


def _precise_enough(request: Request, room: float | None) -> tuple[str, str]:
    """The cheapest method of the quantity's own solver trusted to the accuracy asked for: the
    integration share of the room the model error leaves, or the scene's tolerance."""
    needed = INTEGRATION_SHARE * room if room is not None else request.rtol
    methods = request.quantity.precisions
    method, floor = next(((m, f) for m, f in methods if needed is None or f <= needed), methods[-1])
    asked = "no accuracy asked for" if needed is None else f"{needed:.2g} asked for"
    return method, f"{method}, trusted to {floor:.2g} relative ({asked}; cheapest first)"


def _indicators(outcome: Outcome) -> str:
    """The largest magnitude of each indicator of ``outcome``, in words."""
    parts = [
        f"{key} up to {float(np.max(np.abs(v))):.3g}"
        for key, v in outcome.indicators.items()
        if np.size(v)
    ]
    return ", ".join(parts) or "no indicators"


def _sample(n: int) -> np.ndarray:
    return np.unique(np.linspace(0, n - 1, min(VERIFY_POINTS, n)).round().astype(int))


def _verify(request, rung, outcome, total, compute, models):
    """Compare a sample of points with the next rung up; returns (passed, record, seconds)."""
    rungs = request.quantity.rungs
    if request.alpha is None:
        rungs = tuple(r for r in rungs if r != "exact")
    above = next_rung(rung, rungs)
    if above is None:
        return True, {"against": None, "passed": True, "note": "no rung above"}, 0.0
    idx = _sample(np.size(outcome.values))
    t0 = time.perf_counter()
    att, _ = _attempt(request, above, models, None if request.target is None else request.target)
    try:
        ref = compute(att, idx)
    except (RuntimeError, ArithmeticError) as exc:
        record = {"against": above, "points": idx.tolist(), "passed": None, "note": str(exc)}
        return None, record, time.perf_counter() - t0
    seconds = time.perf_counter() - t0
    v = np.asarray(outcome.values, dtype=float).ravel()[idx]
    r = np.asarray(ref.values, dtype=float).ravel()
    diff = np.abs(v - r) / np.maximum(np.abs(r), np.finfo(float).tiny)
    allowed = np.asarray(total, dtype=float).ravel()[idx] + _relative(ref).ravel() + 1e-12
    passed = bool(np.all(diff <= allowed))
    record = {
        "against": above,
        "points": idx.tolist(),
        "max_difference": float(diff.max()),
        "allowed": float(allowed[np.argmax(diff - allowed)]),
        "passed": passed,
    }
    return passed, record, seconds


def answer(request: Request, compute, models: ErrorModels | None = None):
    """Compute ``request.quantity`` with the cheapest rung that meets its target.

    Parameters
    ----------
    request : Request
    compute : callable
        ``compute(attempt, subset) -> Outcome``; ``subset`` is None (every point) or an index
        array of the points to compute (verification).
    models : ErrorModels, optional
        Default: the measured data shipped with the package.

    Returns
    -------
    (Outcome, Choice)

    Raises
    ------
    AccuracyNotMet
        If no rung meets the target (the message names the quantity, the target and what each
        rung reached), or if the quantity has no rung valid for the request.
    """
    models = models or load_error_models()
    name = request.quantity.name
    tried = []
    rungs = request.rungs
    if not rungs:
        raise AccuracyNotMet(
            f"{name}: no model rung can compute it for this scene "
            f"(model = {request.model!r}, alpha = {request.alpha!r})"
        )
    for rung in rungs:
        found = _try_rung(request, rung, rung == rungs[-1], compute, models, tried)
        if found is not None:
            return found
    target = request.target
    wanted = "its validity limits" if target is None else f"the relative accuracy target {target:g}"
    raise AccuracyNotMet(
        f"{name}: no model rung meets {wanted} (alpha = {request.alpha!r}): " + "; ".join(tried)
    )


def _try_rung(request: Request, rung: str, last: bool, compute, models: ErrorModels, tried: list):
    """Run ``rung``; the (Outcome, Choice) if it is accepted, else None (why goes to ``tried``)."""
    target = request.target
    prior = float(np.max(model_error(request, rung, None, models)))
    if not math.isfinite(prior):
        alpha_max = models.reduction_alpha_max(request.quantity.reduction_keys)
        tried.append(
            f"{rung} skipped: alpha = {request.alpha} is beyond the measured range of its "
            f"error model (alpha <= {alpha_max:g})"
        )
        return None
    if target is not None and prior > target:
        tried.append(f"{rung} skipped: its measured model error {prior:.2g} > target")
        return None
    room = None if target is None else max(target - prior, 0.1 * target)
    attempt, why = _attempt(request, rung, models, room)
    t0 = time.perf_counter()
    try:
        outcome = compute(attempt, None)
    except (RuntimeError, ArithmeticError) as exc:  # the rung's solver failed: go up
        tried.append(f"{rung}: its solver failed ({exc})")
        return None
    seconds = time.perf_counter() - t0
    merr = np.broadcast_to(model_error(request, rung, outcome, models), np.shape(outcome.values))
    ierr = _relative(outcome)
    total = merr + ierr
    est = float(np.max(total)) if total.size else 0.0
    if not math.isfinite(est) and not last:
        limits = request.quantity.limits(models)
        tried.append(
            f"{rung}: outside the validity of its error model ({_indicators(outcome)}"
            + (f"; {limits})" if limits else ")")
        )
        return None
    if target is not None and not est <= target:
        tried.append(
            f"{rung}: error estimate {est:.2g} (model {float(np.max(merr)):.2g}, "
            f"integration {float(np.max(ierr)):.2g}) > target"
        )
        return None
    verification = None
    if request.verify:
        passed, verification, vsec = _verify(request, rung, outcome, total, compute, models)
        seconds += vsec
        if passed is None:
            tried.append(
                f"not verified: the {verification['against']} rung failed on the sample "
                f"({verification['note']})"
            )
        elif not passed:
            tried.append(
                f"{rung}: verification against {verification['against']} failed "
                f"(difference {verification['max_difference']:.2g} > "
                f"{verification['allowed']:.2g})"
            )
            return None
    reason = "; ".join([_lead(request, est, outcome) + f": {rung}", why, *tried])
    reason = "; ".join([reason, *request.quantity.notes(rung)])
    choice = Choice(
        quantity=request.quantity.name,
        model=rung,
        method=request.method_label
        or (
            attempt.method
            if attempt.integrator is None
            else f"{attempt.method}:{attempt.integrator}"
        ),
        tolerance=attempt.rtol,
        error_estimate=est,
        seconds=round(seconds, 4),
        reason=reason,
        target=target,
        meets_target=None if target is None else bool(est <= target),
        model_error=float(np.max(merr)) if merr.size else 0.0,
        integration_error=float(np.max(ierr)) if ierr.size else 0.0,
        verification=verification,
    )
    return outcome, choice


def _lead(request: Request, est: float, outcome: Outcome) -> str:
    """The first words of a choice's reason."""
    if request.model is not None:
        lead = "model fixed by the scene"
    elif request.target is not None:
        lead = "lowest rung meeting the target"
    else:
        lead = "lowest valid rung"
    if not math.isfinite(est):
        lead += (
            f" (outside the validity of its error model: no error estimate; {_indicators(outcome)})"
        )
    return lead
