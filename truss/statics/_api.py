"""Public statics API: critical points, equilibria, branches, imperfect folds, periods.

Units: μ and ψ are dimensionless (see :mod:`truss.symbolic`); frequencies are per natural time
``t̂ = α √(k/m) t`` and periods are given both in natural time units and in units of ``t_osc``
(the paper's time ``t̃ = t̂ / t_osc``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import fsolve

from ..codegen import MODELS, coefficient_values, is_reduced, param_vector
from ..codegen import load_model as load
from ..constants import BETA, L0C, MU_C, MU_STAR, T_OSC
from ..validation import (
    DALPHA_MAX,
    MU0_MAX,
    ParameterError,
    as_beta,
    as_choice,
    as_finite,
    as_in_range,
    as_l0c,
    as_positive,
)
from . import _closed_form as cf
from ._continuation import Branch, continue_branch
from ._equilibrium import Equilibrium, analyse, newton_equilibrium

__all__ = [
    "CriticalPoints",
    "critical_points",
    "equilibrium",
    "branch",
    "imperfect_fold",
    "oscillation_periods",
    "natural_period",
    "truss_for_thresholds",
    "to_reduced",
    "from_reduced",
]

_STATES = ("inverted", "natural", "saddle")


# --------------------------------------------------------------------------- exact-model bridge
def to_reduced(
    model: str,
    y,
    *,
    mu: float,
    dalpha: float = 0.0,
    alpha: float | None = None,
    beta: float = BETA,
    l0c: float = L0C,
):
    """A model state ``y`` as reduced variables ``(ψ_S, ψ_A, dψ_S/dt̂, dψ_A/dt̂)``.

    Identity for the reduced models; for ``"exact"`` the generated ``exact.to_reduced``
    (θ = atan2(y, x) of each side spring, ψ_S = (θ_L+θ_R)/(2α), ψ_A = (θ_L−θ_R)/α).
    ``y`` may have shape ``(NSTATE, ...)``.
    """
    y = np.asarray(y, dtype=float)
    if is_reduced(model):
        return y
    p = param_vector(model, mu=mu, dalpha=dalpha, beta=beta, l0c=l0c, alpha=alpha)
    return np.asarray(load(model).to_reduced(y, *p), dtype=float)[:4]


def from_reduced(
    model: str,
    z,
    *,
    mu: float,
    dalpha: float = 0.0,
    alpha: float | None = None,
    beta: float = BETA,
    l0c: float = L0C,
    dmu: float = 0.0,
):
    """Inverse of :func:`to_reduced`; for ``"exact"`` the widths W_S, W_A are put at their
    slaved leading-order values (generated ``exact.from_reduced``; ``dmu`` = dμ/dt̂)."""
    z = np.asarray(z, dtype=float)
    if is_reduced(model):
        return z
    p = param_vector(model, mu=mu, dalpha=dalpha, beta=beta, l0c=l0c, alpha=alpha)
    return np.asarray(load(model).from_reduced(z, *p, dmu=dmu), dtype=float)


# --------------------------------------------------------------------------- critical points
@dataclass(frozen=True)
class CriticalPoints:
    """Closed-form critical points of the perfect reduced model.

    Attributes
    ----------
    mu_c, psi_c : float or None
        Asymmetric instability (pitchfork) of the inverted state: ``f(ψ_c; μ_c) = 0``; None
        when it does not lie on the inverted branch (then the fold is first).
    mu_star, psi_star : float
        Fold of the symmetric branches.
    t_osc : float
        Period (natural time units) of the symmetric mode of the natural state at ``μ = 1/4``:
        the paper's t_osc (printed 9.477).
    t_osc_at_mu_c : float or None
        The same period at ``μ = μ_c``.
    mu_loss : float
        Where the inverted state is lost when μ decreases (``μ_c`` or ``μ*``).
    loss : str
        ``"pitchfork"`` (asymmetric, the truss with the paper's parameters) or ``"fold"``.
    coefficients : dict
        a0..a4, b1..b4.
    """

    mu_c: float | None
    psi_c: float | None
    mu_star: float
    psi_star: float
    t_osc: float
    t_osc_at_mu_c: float | None
    coefficients: dict
    mu_loss: float
    loss: str


def _truss(beta, l0c) -> tuple[float, float]:
    """β and L0C in their physical ranges (:mod:`truss.validation`)."""
    return as_beta("beta", beta), as_l0c("l0c", l0c)


#: Largest |μ| of the statics API: ten times MU0_MAX, because the adiabatic start of an
#: experiment solves for equilibria up to μ0 + 32 (``truss.dynamics._adiabatic.MAX_LIFT``).
MU_MAX: float = 10 * MU0_MAX


def _mu(mu) -> float:
    """An end-shortening with |μ| <= MU_MAX."""
    return as_in_range("mu", mu, -MU_MAX, MU_MAX)


def natural_period(mu: float = 0.25, *, beta: float = BETA, l0c: float = L0C) -> float:
    """Period (natural time units) of the symmetric mode of the natural state of the reduced
    model at ``mu`` (δα̂ = 0). At ``μ = 1/4`` this is the paper's ``t_osc``."""
    coef = coefficient_values(beta, l0c)
    psi = cf.symmetric_equilibria(as_finite("mu", mu), coef)["natural"]
    m_s, _ = cf.modal_masses(
        load("quartic").kinetic,
        param_vector("quartic", mu=mu, dalpha=0.0, beta=beta, l0c=l0c, alpha=None),
    )
    return 2 * math.pi / cf.omega_symmetric(psi, mu, coef, m_s)


def critical_points(*, beta: float = BETA, l0c: float = L0C) -> CriticalPoints:
    """μ_c, μ* (closed forms in a_i, b_i) and the natural-state period ``t_osc``."""
    beta, l0c = _truss(beta, l0c)
    coef = coefficient_values(beta, l0c)
    try:
        mu_c, psi_c = cf.pitchfork_closed_form(coef)
    except cf.NoAsymmetricInstability:
        mu_c = psi_c = None
    mu_star, psi_star = cf.fold_closed_form(coef)
    mu_loss, loss = cf.loss_of_inverted_state(coef)
    return CriticalPoints(
        mu_c=mu_c,
        psi_c=psi_c,
        mu_star=mu_star,
        psi_star=psi_star,
        t_osc=natural_period(0.25, beta=beta, l0c=l0c),
        t_osc_at_mu_c=None if mu_c is None else natural_period(mu_c, beta=beta, l0c=l0c),
        coefficients=coef,
        mu_loss=mu_loss,
        loss=loss,
    )


# --------------------------------------------------------------------------- equilibria
def _classifier(model, q, mu, dalpha, alpha, beta, l0c):
    """Map a position eigenvector of the model to its (ψ_S, ψ_A) direction (None: identity)."""
    if is_reduced(model):
        return None
    n = len(q)
    kw = dict(mu=mu, dalpha=dalpha, alpha=alpha, beta=beta, l0c=l0c)
    base = to_reduced(model, np.concatenate([q, np.zeros(n)]), **kw)

    def classify(v):
        eps = 1e-7
        z = to_reduced(model, np.concatenate([q + eps * v, np.zeros(n)]), **kw)
        return (z[0] - base[0]) / eps, (z[1] - base[1]) / eps

    return classify


def _reduced_guess(state: str, mu: float, coef: dict) -> np.ndarray:
    roots = cf.symmetric_equilibria(mu, coef)
    psi = roots[state]
    if psi is None:
        raise ParameterError(
            f"the {state} state does not exist at mu={mu:g} (the symmetric branches fold at "
            f"mu*={cf.fold_closed_form(coef)[0]:.6g}; mu must be above it)"
        )
    return np.array([psi, 0.0])


def equilibrium(
    mu: float,
    *,
    state: str = "inverted",
    dalpha: float = 0.0,
    model: str = "quartic",
    beta: float = BETA,
    l0c: float = L0C,
    alpha: float | None = None,
) -> Equilibrium:
    """The equilibrium of a model at ``mu``, continued in δα̂ from the perfect symmetric state.

    Parameters
    ----------
    mu : float
        End-shortening (dimensionless).
    state : {"inverted", "natural", "saddle"}
        Which symmetric state of the perfect model to start from.
    dalpha : float
        Imperfection δα̂ = δα/α (dimensionless).
    model : {"linear", "quartic", "exact"}
    alpha : float, optional
        Clamp angle α in radians (exact model only).

    Returns
    -------
    Equilibrium
        Positions in the model's coordinates, stability, modes (frequencies per natural time).
    """
    as_choice("state", state, _STATES)
    as_choice("model", model, MODELS)
    mu = _mu(mu)
    dalpha = as_in_range("dalpha", dalpha, -DALPHA_MAX, DALPHA_MAX)
    beta, l0c = _truss(beta, l0c)
    coef = coefficient_values(beta, l0c)
    mod = load(model)
    z = _reduced_guess(state, mu, coef)
    q = (
        z
        if is_reduced(model)
        else from_reduced(
            model,
            np.concatenate([z, [0.0, 0.0]]),
            mu=mu,
            dalpha=0.0,
            alpha=alpha,
            beta=beta,
            l0c=l0c,
        )[: mod.NSTATE // 2]
    )
    # homotopy in δα̂ (a few steps suffice; Newton is quadratic on each)
    nsteps = 1 if abs(dalpha) < 1e-2 else int(math.ceil(abs(dalpha) / 1e-2))
    for k in range(1, nsteps + 1):
        p = param_vector(model, mu=mu, dalpha=dalpha * k / nsteps, beta=beta, l0c=l0c, alpha=alpha)
        try:
            q = newton_equilibrium(mod, q, p)
        except RuntimeError as exc:
            raise ParameterError(
                f"no {state} equilibrium of the {model} model at mu={mu:g}, "
                f"dalpha={dalpha * k / nsteps:g} ({exc}); for dalpha != 0 the inverted state is "
                "lost at the imperfect fold (truss.statics.imperfect_fold), above mu_c"
            ) from None
    return analyse(mod, q, p, mu, classify=_classifier(model, q, mu, dalpha, alpha, beta, l0c))


def branch(
    mu0: float = 0.35,
    *,
    mu_min: float = 0.2,
    mu_max: float | None = None,
    state: str = "inverted",
    dalpha: float = 0.0,
    model: str = "quartic",
    beta: float = BETA,
    l0c: float = L0C,
    alpha: float | None = None,
    h_max: float = 2e-2,
    stop_at_fold: bool = False,
) -> Branch:
    """Continue the equilibrium branch through the given state at ``mu0`` towards smaller μ.

    The continuation stops when μ leaves ``[mu_min, mu_max]`` (default ``mu_max = mu0 + 0.3``).
    Folds are passed (pseudo-arclength); folds and branch points are located (see
    :mod:`truss.statics._continuation`). Returns a :class:`Branch` with ``special`` points;
    its positions are (ψ_S, ψ_A) for the reduced models and (ψ_S, ψ_A, W_S, W_A) for the exact
    truss (continued in that chart, which is well scaled at small α).
    """
    if mu_max is None:
        mu_max = mu0 + 0.3
    eq = equilibrium(mu0, state=state, dalpha=dalpha, model=model, beta=beta, l0c=l0c, alpha=alpha)
    mod = load(model)

    def make_params(mu):
        return param_vector(model, mu=mu, dalpha=dalpha, beta=beta, l0c=l0c, alpha=alpha)

    if is_reduced(model):
        return continue_branch(
            mod,
            eq.q,
            mu0,
            make_params,
            mu_min=mu_min,
            mu_max=mu_max,
            direction=-1.0,
            h_max=h_max,
            stop_at_fold=stop_at_fold,
        )
    # exact truss: continue in the well-scaled chart z = (ψ_S, ψ_A, W_S, W_A); the branch's
    # ``q`` then holds (ψ_S, ψ_A, W_S, W_A) and special points likewise.
    n = mod.NSTATE // 2

    def Q(z, mu):
        w = np.array([z[0], z[1], 0.0, 0.0, z[2], z[3], 0.0, 0.0])
        return np.asarray(mod.from_widths(w, mu, alpha), dtype=float)[:n]

    z0 = np.asarray(mod.to_reduced(np.concatenate([eq.q, np.zeros(n)]), *make_params(mu0)))
    z0 = np.array([z0[0], z0[1], z0[4], z0[5]])
    return continue_branch(
        mod,
        z0,
        mu0,
        make_params,
        mu_min=mu_min,
        mu_max=mu_max,
        direction=-1.0,
        h_max=h_max,
        stop_at_fold=stop_at_fold,
        chart=Q,
    )


def imperfect_fold(
    dalpha,
    *,
    mu0: float = 0.3,
    model: str = "quartic",
    beta: float = BETA,
    l0c: float = L0C,
    alpha: float | None = None,
) -> np.ndarray:
    """μ at which the inverted state of the imperfect truss is lost (its first fold).

    Parameters
    ----------
    dalpha : float or array_like
        Imperfections δα̂ (each ≠ 0; for δα̂ = 0 the loss is the pitchfork μ_c).
    model : {"quartic", "exact"}
        The linear-in-ψ_A model has no fold: its equilibrium ψ_A = a0 δα̂/(2 f) diverges at μ_c.

    Returns
    -------
    ndarray
        μ_fold(δα̂), same shape as ``dalpha``.
    """
    if model == "linear":
        raise ParameterError(
            "model must be 'quartic' or 'exact' for the imperfect fold (the linear model's "
            "equilibrium has a pole at mu_c, not a fold)"
        )
    d = np.atleast_1d(np.asarray(dalpha, dtype=float))
    out = np.empty_like(d)
    cp = critical_points(beta=beta, l0c=l0c)
    for i, di in enumerate(d):
        as_in_range("dalpha", di, -DALPHA_MAX, DALPHA_MAX)
        if di == 0:
            out[i] = cp.mu_loss
            continue
        # the turn of the branch has size ~|δα̂|^{1/3} in ψ_A: keep the steps well below it
        h_max = float(min(5e-3, 2e-2 * abs(di) ** (1 / 3)))
        br = branch(
            mu0,
            mu_min=0.0,
            dalpha=di,
            model=model,
            beta=beta,
            l0c=l0c,
            alpha=alpha,
            h_max=h_max,
            stop_at_fold=True,
        )
        folds = [s for s in br.special if s.kind == "fold"]
        if not folds:
            raise RuntimeError(f"no fold found on the inverted branch for dalpha={di:g}")
        if cp.loss == "pitchfork" and not folds[0].mu > cp.mu_c - 1e-9:
            raise RuntimeError(
                f"the continuation for dalpha={di:g} left the inverted branch (fold at "
                f"mu={folds[0].mu:.6g} < mu_c={cp.mu_c:.6g}); this is a bug, please report it"
            )
        out[i] = folds[0].mu
    return out.reshape(np.shape(dalpha))


def oscillation_periods(
    mu: float = 0.25,
    *,
    dalpha: float = 0.0,
    model: str = "quartic",
    beta: float = BETA,
    l0c: float = L0C,
    alpha: float | None = None,
    t_osc: float = T_OSC,
) -> list[dict]:
    """Small-oscillation periods of each mode about each existing state at ``mu``.

    Returns
    -------
    list of dict
        One row per (state, mode): ``state``, ``mode``, ``stable``, ``omega`` (per natural
        time, None if unstable), ``period_natural`` (natural time units), ``period_t_osc``
        (in units of ``t_osc``).
    """
    t_osc = as_positive("t_osc", t_osc)
    beta, l0c = _truss(beta, l0c)
    mu = _mu(mu)
    dalpha = as_in_range("dalpha", dalpha, -DALPHA_MAX, DALPHA_MAX)
    rows = []
    for state in ("inverted", "natural"):
        try:
            eq = equilibrium(
                mu, state=state, dalpha=dalpha, model=model, beta=beta, l0c=l0c, alpha=alpha
            )
        except ParameterError:
            continue
        for m in eq.modes[:2]:
            rows.append(
                {
                    "state": state,
                    "mode": m.kind,
                    "stable": m.omega is not None,
                    "omega": m.omega,
                    "period_natural": m.period,
                    "period_t_osc": None if m.period is None else m.period / t_osc,
                }
            )
    return rows


def truss_for_thresholds(
    mu_c: float = MU_C,
    mu_star: float = MU_STAR,
    *,
    guess: tuple[float, float] = (BETA, L0C),
) -> tuple[float, float]:
    """The (β, L0C) for which the closed forms give the requested μ_c and μ*.

    Solved by Newton's method (``scipy.optimize.fsolve``) on the two closed forms.

    Raises
    ------
    RuntimeError
        If the solve does not converge to 1e-12.
    """
    mu_c = as_positive("mu_c", mu_c)
    mu_star = as_positive("mu_star", mu_star)
    try:
        guess = tuple(guess)
        guess = (as_beta("guess[0] (beta)", guess[0]), as_l0c("guess[1] (l0c)", guess[1]))
    except (TypeError, IndexError, ValueError) as exc:
        if isinstance(exc, ParameterError):
            raise
        raise ParameterError(f"guess must be a pair (beta, l0c) (got {guess!r})") from None
    if not mu_c > mu_star:
        raise ParameterError(f"mu_c must be > mu_star (got mu_c={mu_c}, mu_star={mu_star})")

    def resid(x):
        b, lc = np.exp(x)
        coef = coefficient_values(b, lc)
        return [cf.pitchfork_closed_form(coef)[0] - mu_c, cf.fold_closed_form(coef)[0] - mu_star]

    x, info, ier, msg = fsolve(resid, np.log(guess), full_output=True, xtol=1e-13)
    if max(abs(np.asarray(resid(x)))) > 1e-12:
        raise RuntimeError(f"calibration did not converge: {msg}")
    b, lc = np.exp(x)
    return float(b), float(lc)


@dataclass(frozen=True)
class ExactCriticalPoints:
    """Critical points of the perfect *exact* truss at a finite clamp angle.

    Attributes
    ----------
    alpha : float
        Clamp angle (radians).
    mu_c : float
        The asymmetric branch point of the inverted branch (dimensionless).
    mu_star : float
        The fold of the symmetric branch.
    t_osc : float
        Period of the symmetric mode of the natural state at μ = 1/4 (natural time units).
    tolerance : float
        Relative accuracy of the located points (the continuation's corrector tolerance).
    """

    alpha: float
    mu_c: float
    mu_star: float
    t_osc: float
    tolerance: float


def exact_critical_points(
    alpha: float, *, beta: float = BETA, l0c: float = L0C
) -> ExactCriticalPoints:
    """μ_c, μ* and t_osc of the exact truss at clamp angle ``alpha`` (radians), by
    continuation of the inverted branch (located branch point and fold) and the small
    oscillations of the natural state; the reduced closed forms are their α → 0 limit."""
    alpha = as_in_range("alpha (radians)", alpha, 0.0, 1.0, lo_open=True, hi_open=True)
    beta, l0c = _truss(beta, l0c)
    b = branch(0.35, model="exact", alpha=alpha, mu_min=0.2, beta=beta, l0c=l0c)
    found = {s.kind: s.mu for s in b.special}
    if "branch-point" not in found or "fold" not in found:
        raise RuntimeError(
            f"the exact truss at alpha = {alpha:g} has no branch point and fold between "
            f"mu = 0.2 and 0.65 (found {sorted(found)})"
        )
    rows = oscillation_periods(0.25, model="exact", alpha=alpha, beta=beta, l0c=l0c)
    t_osc = next(
        r["period_natural"] for r in rows if r["state"] == "natural" and r["mode"] == "symmetric"
    )
    return ExactCriticalPoints(alpha, found["branch-point"], found["fold"], t_osc, 1e-10)
