"""Pseudo-arclength continuation of equilibria in μ, with fold and branch-point detection.

The unknowns are ``X = (q, μ)`` (``n + 1`` numbers) and the equations ``F(X) = a(q, 0; μ) = 0``
(accelerations of the generated model at zero velocity). From a point ``X_k`` with unit tangent
``τ_k`` (null vector of ``F_X``), the predictor ``X_k + h τ_k`` is corrected by Newton's method on
``F(X) = 0``, ``τ_k · (X - X_k) = h``; the arclength parametrisation passes folds.

Test functions, evaluated at every point and bracketed by a sign change:

* **fold** (saddle-node): the μ-component of the oriented tangent, ``τ_μ``;
* **branch point** (e.g. the pitchfork of the perfect truss): ``det [F_X; τᵀ]``, which changes
  sign at a simple branch point and not at a fold;
* ``det F_q`` changes sign at both (a change of stability along the branch).

A bracketed special point is located by Brent's method on the arclength ``s`` of the step, the
test function being evaluated at the corrected point ``X(s)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ._equilibrium import accel, accel_jacobian

__all__ = ["SpecialPoint", "Branch", "PlainSystem", "ChartSystem", "continue_branch"]


@dataclass(frozen=True)
class SpecialPoint:
    """A fold or branch point located on a branch.

    Attributes
    ----------
    kind : {"fold", "branch-point"}
    mu : float
        End-shortening at the point.
    q : ndarray
        Positions at the point.
    """

    kind: str
    mu: float
    q: np.ndarray


@dataclass
class Branch:
    """A continued branch: points ``X = (q, μ)`` in order of arclength, with stability flags."""

    X: np.ndarray
    stable: np.ndarray
    special: list = field(default_factory=list)

    @property
    def mu(self) -> np.ndarray:
        """μ along the branch."""
        return self.X[:, -1]

    @property
    def q(self) -> np.ndarray:
        """Positions along the branch, shape (npoints, n)."""
        return self.X[:, :-1]


class PlainSystem:
    """``F(q, μ) = a(q, 0; μ)`` of a generated model in its own position coordinates."""

    def __init__(self, model, make_params):
        self.model = model
        self.make_params = make_params

    def F(self, X):
        return accel(self.model, X[:-1], self.make_params(X[-1]))

    def FX(self, X):
        q, mu = X[:-1], X[-1]
        Fq = accel_jacobian(self.model, q, self.make_params(mu))
        h = 1e-6 * max(1.0, abs(mu))
        Fmu = self.F(np.concatenate([q, [mu + h]])) - self.F(np.concatenate([q, [mu - h]]))
        return Fq, Fmu / (2 * h)

    def positions(self, X):
        return X[:-1].copy()

    def rounding(self, X, F) -> float:
        """Rounding noise of ``F`` at ``X``: its change under perturbations of the positions by
        a few units in the last place (deterministic)."""
        q, mu = self.positions(X), X[-1]
        level = 1e-300
        for k in range(1, 4):
            qp = q * (1 + k * 2.0**-52 * np.cos(np.arange(q.size) + k))
            level = max(
                level,
                np.linalg.norm(
                    self._from_accel(X, accel(self.model, qp, self.make_params(mu))) - F
                ),
            )
        return level

    def _from_accel(self, X, a):
        return a


class ChartSystem(PlainSystem):
    """Equilibria in well-scaled chart coordinates ``z`` with positions ``q = Q(z, μ)``.

    The equations are ``G(z, μ) = (∂Q/∂z)⁻¹ a(Q(z, μ), 0; μ) = 0`` (accelerations expressed in
    the chart), with ``G_z = (∂Q/∂z)⁻¹ a_q ∂Q/∂z`` at a solution (the term with the derivative
    of ``(∂Q/∂z)⁻¹`` multiplies ``a = 0``) and ``G_μ`` by central differences. Used for the exact
    truss with ``z = (ψ_S, ψ_A, W_S, W_A)``, whose mass coordinates are badly scaled
    (``x ≈ 1 - O(α²)``, ``y = O(α)``).
    """

    def __init__(self, model, make_params, Q):
        super().__init__(model, make_params)
        self.Q = Q

    def _dQ(self, z, mu):
        n = z.size
        D = np.empty((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = 1e-6 * max(1.0, abs(z[j]))
            D[:, j] = (self.Q(z + e, mu) - self.Q(z - e, mu)) / (2 * e[j])
        return D

    def F(self, X):
        z, mu = X[:-1], X[-1]
        q = self.Q(z, mu)
        return np.linalg.solve(self._dQ(z, mu), accel(self.model, q, self.make_params(mu)))

    def FX(self, X):
        z, mu = X[:-1], X[-1]
        D = self._dQ(z, mu)
        Fq = accel_jacobian(self.model, self.Q(z, mu), self.make_params(mu))
        Gz = np.linalg.solve(D, Fq @ D)
        h = 1e-6 * max(1.0, abs(mu))
        Gmu = self.F(np.concatenate([z, [mu + h]])) - self.F(np.concatenate([z, [mu - h]]))
        return Gz, Gmu / (2 * h)

    def positions(self, X):
        return self.Q(X[:-1], X[-1])

    def _from_accel(self, X, a):
        return np.linalg.solve(self._dQ(X[:-1], X[-1]), a)


def _tangent(sys, X, prev=None):
    Fq, Fmu = sys.FX(X)
    _, _, vt = np.linalg.svd(np.column_stack([Fq, Fmu]))
    t = vt[-1]
    if prev is not None and np.dot(t, prev) < 0:
        t = -t
    return t / np.linalg.norm(t)


def _correct(sys, Xp, X0, t0, h, tol=1e-12, maxiter=25):
    """Newton corrector on ``F(X) = 0``, ``t0 · (X - X0) = h``.

    Converged when the step is below ``tol`` (relative), or when the residual is at the rounding
    level of ``F`` (close to a branch point the bordered matrix is singular and the step
    stagnates along the null direction while the point is on the branch). The linear solves use
    a truncated SVD so that a near-null direction gets no step.
    """
    X = Xp.copy()
    for it in range(maxiter):
        F = sys.F(X)
        g = np.dot(t0, X - X0) - h
        Fq, Fmu = sys.FX(X)
        J = np.vstack([np.column_stack([Fq, Fmu]), t0])
        dX = np.linalg.lstsq(J, -np.concatenate([F, [g]]), rcond=1e-10)[0]
        X = X + dX
        size = np.linalg.norm(dX) / max(1.0, np.linalg.norm(X))
        if size < tol:
            return X
        if it >= 1 and size < 1e-6:
            Fn = sys.F(X)
            if np.linalg.norm(Fn) <= 100 * sys.rounding(X, Fn):
                return X
    raise RuntimeError("continuation corrector did not converge")


def _tests(sys, X, t):
    Fq, Fmu = sys.FX(X)
    aug = np.vstack([np.column_stack([Fq, Fmu]), t])
    lam = np.linalg.eigvals(Fq).real
    return t[-1], np.linalg.det(aug), bool(np.all(lam < 0))


def continue_branch(
    model,
    q0,
    mu0: float,
    make_params,
    *,
    mu_min: float,
    mu_max: float = np.inf,
    direction: float = -1.0,
    h: float = 2e-3,
    h_min: float = 1e-7,
    h_max: float = 2e-2,
    max_points: int = 5000,
    stop_at_fold: bool = False,
    chart=None,
) -> Branch:
    """Continue the equilibrium through ``(q0, mu0)`` by pseudo-arclength.

    Parameters
    ----------
    model : module
        A generated model module.
    q0 : array_like
        An equilibrium (or a good guess) at ``mu0``, in chart coordinates if ``chart`` is given.
    make_params : callable
        ``make_params(mu) -> tuple`` of the model's parameters.
    mu_min, mu_max : float
        The continuation stops when μ leaves ``[mu_min, mu_max]``.
    direction : float
        Initial sign of dμ/ds (-1: towards smaller μ, i.e. unloading).
    h, h_min, h_max : float
        Initial, minimal and maximal arclength step (in the (q, μ) Euclidean norm).
    stop_at_fold : bool
        Stop at the first located fold.
    chart : callable, optional
        ``Q(z, mu) -> q``: continue in the coordinates ``z`` (see :class:`ChartSystem`).

    Returns
    -------
    Branch
        ``X`` holds ``(z, μ)`` (chart coordinates if a chart was used); special points carry
        chart coordinates too.
    """
    sys = (
        PlainSystem(model, make_params) if chart is None else ChartSystem(model, make_params, chart)
    )
    X = np.concatenate([np.asarray(q0, dtype=float), [mu0]])
    X = _correct(sys, X, X, np.eye(X.size)[-1], 0.0)  # equilibrium at fixed μ = mu0
    t = _tangent(sys, X)
    if np.sign(t[-1]) != np.sign(direction) and t[-1] != 0:
        t = -t
    tau, det, stable = _tests(sys, X, t)
    pts, stab, special = [X], [stable], []
    for _ in range(max_points):
        try:
            Xn = _correct(sys, X + h * t, X, t, h)
        except (RuntimeError, np.linalg.LinAlgError):
            h *= 0.5
            if h < h_min:
                raise RuntimeError("continuation step fell below h_min") from None
            continue
        tn = _tangent(sys, Xn, prev=t)
        if np.dot(tn, t) < 0.5:  # the tangent turned by > 60°: the step was too long
            h *= 0.5
            if h < h_min:
                raise RuntimeError("continuation step fell below h_min") from None
            continue
        taun, detn, stablen = _tests(sys, Xn, tn)
        found = []
        try:
            for kind, a, b, idx in (("fold", tau, taun, 0), ("branch-point", det, detn, 1)):
                if a * b < 0:
                    found.append(_locate(sys, X, t, h, idx, kind))
        except (RuntimeError, ValueError, np.linalg.LinAlgError):
            # the corrector failed inside the bracket: retry with a shorter step
            h *= 0.5
            if h < h_min:
                raise RuntimeError("could not locate a special point (step below h_min)") from None
            continue
        special.extend(sorted(found, key=lambda sp: np.dot(t, np.append(sp.q, sp.mu) - X)))
        pts.append(Xn)
        stab.append(stablen)
        X, t, tau, det = Xn, tn, taun, detn
        h = min(h * 1.3, h_max)
        if not (mu_min <= X[-1] <= mu_max):
            break
        if stop_at_fold and any(s.kind == "fold" for s in special):
            break
    return Branch(X=np.array(pts), stable=np.array(stab), special=special)


def _locate(sys, X0, t0, h, idx, kind) -> SpecialPoint:
    def test(s):
        Xs = _correct(sys, X0 + s * t0, X0, t0, s)
        return _tests(sys, Xs, _tangent(sys, Xs, prev=t0))[idx]

    s = brentq(test, 0.0, h, xtol=1e-14, rtol=1e-14, maxiter=200)
    Xs = _correct(sys, X0 + s * t0, X0, t0, s)
    return SpecialPoint(kind=kind, mu=float(Xs[-1]), q=Xs[:-1].copy())
