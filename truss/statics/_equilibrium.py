"""Equilibria of any generated model, their stability and small-oscillation modes.

A generated model has ``NSTATE = 2 n`` states ``y = (q, q̇)`` (positions first, then their
natural-time derivatives) and ``rhs(t, y, *params) = (q̇, a(q, q̇))``. An equilibrium is a
``q`` with ``a(q, 0) = 0``; linearising about it, ``q̈ = A δq`` with ``A = ∂a/∂q = -M⁻¹ H``
(``M`` mass matrix, ``H`` Hessian of the potential); velocity terms are quadratic and drop out.
The state is stable when every eigenvalue ``λ`` of ``A`` is real and negative, and the angular
frequencies are ``ω = sqrt(-λ)`` per natural time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..validation import ParameterError

__all__ = ["Mode", "Equilibrium", "accel", "accel_jacobian", "newton_equilibrium", "analyse"]


@dataclass(frozen=True)
class Mode:
    """One small-oscillation mode about an equilibrium.

    Attributes
    ----------
    eigenvalue : float
        Eigenvalue ``λ`` of ``A = ∂a/∂q`` (per natural time squared); ``λ < 0`` is stable.
    omega : float or None
        Angular frequency ``sqrt(-λ)`` per natural time (None if ``λ >= 0``).
    period : float or None
        ``2π/ω`` in natural time units (None if unstable).
    vector : ndarray
        Eigenvector in the model's position coordinates.
    kind : str
        ``"symmetric"`` or ``"antisymmetric"`` (dominant reduced component), or ``"mode<i>"``.
    """

    eigenvalue: float
    omega: float | None
    period: float | None
    vector: np.ndarray
    kind: str


@dataclass(frozen=True)
class Equilibrium:
    """An equilibrium of a generated model.

    Attributes
    ----------
    q : ndarray
        Positions (model coordinates; ψ_S, ψ_A for the reduced models).
    mu : float
        End-shortening μ (dimensionless).
    stable : bool
    modes : tuple of Mode
        Sorted by decreasing eigenvalue: unstable and slowest modes first.
    """

    q: np.ndarray
    mu: float
    stable: bool
    modes: tuple = field(default_factory=tuple)

    def mode(self, kind: str) -> Mode:
        """The mode of a given kind (``"symmetric"`` or ``"antisymmetric"``)."""
        for m in self.modes:
            if m.kind == kind:
                return m
        raise KeyError(kind)


def accel(model, q, params) -> np.ndarray:
    """Accelerations ``a(q, 0)`` (per natural time squared) of a generated model."""
    n = model.NSTATE // 2
    y = np.concatenate([np.asarray(q, dtype=float), np.zeros(n)])
    return np.asarray(model.rhs(0.0, y, *params), dtype=float)[n:]


def accel_jacobian(model, q, params) -> np.ndarray:
    """``A = ∂a/∂q`` at zero velocity, from the generated Jacobian."""
    n = model.NSTATE // 2
    y = np.concatenate([np.asarray(q, dtype=float), np.zeros(n)])
    return np.asarray(model.jac(0.0, y, *params), dtype=float)[n:, :n]


def newton_equilibrium(model, q0, params, *, tol: float = 1e-13, maxiter: int = 50) -> np.ndarray:
    """Solve ``a(q, 0) = 0`` by Newton's method from ``q0``.

    Raises
    ------
    RuntimeError
        If Newton does not converge (the message gives the residual).
    """
    q = np.array(q0, dtype=float)
    res = accel(model, q, params)
    for _ in range(maxiter):
        J = accel_jacobian(model, q, params)
        try:
            dq = np.linalg.solve(J, -res)
        except np.linalg.LinAlgError:
            raise RuntimeError("singular Jacobian in the equilibrium solve") from None
        # damped step: never increase the residual by more than a factor 2
        lam = 1.0
        for _ in range(30):
            q_new = q + lam * dq
            res_new = accel(model, q_new, params)
            if np.all(np.isfinite(res_new)) and np.linalg.norm(res_new) <= 2 * np.linalg.norm(res):
                break
            lam *= 0.5
        q, res = q_new, res_new
        if np.linalg.norm(lam * dq) <= tol * max(1.0, np.linalg.norm(q)) and np.linalg.norm(
            res
        ) <= 1e-10 * max(1.0, np.abs(q).max()):
            return q
    raise RuntimeError(
        f"equilibrium solve did not converge (residual {np.linalg.norm(res):.3g} after "
        f"{maxiter} Newton steps)"
    )


def analyse(model, q, params, mu: float, classify=None) -> Equilibrium:
    """Stability and modes of the equilibrium ``q``.

    Parameters
    ----------
    classify : callable, optional
        ``classify(vector) -> (ds, da)``: the (ψ_S, ψ_A) components of a position eigenvector,
        used to name the modes. Identity on the first two components by default.
    """
    A = accel_jacobian(model, q, params)
    lam, vec = np.linalg.eig(A)
    if np.max(np.abs(lam.imag)) > 1e-9 * max(1.0, np.max(np.abs(lam.real))):
        raise ParameterError("the linearisation has complex eigenvalues: not a conservative model")
    lam = lam.real
    vec = vec.real
    order = np.argsort(-lam)  # slowest (or unstable) modes first
    modes = []
    for i in order:
        v = vec[:, i] / np.linalg.norm(vec[:, i])
        ds, da = classify(v) if classify is not None else (v[0], v[1])
        kind = "symmetric" if abs(ds) >= abs(da) else "antisymmetric"
        omega = math.sqrt(-lam[i]) if lam[i] < 0 else None
        modes.append(
            Mode(
                eigenvalue=float(lam[i]),
                omega=omega,
                period=2 * math.pi / omega if omega else None,
                vector=v,
                kind=kind,
            )
        )
    return Equilibrium(
        q=np.asarray(q, float), mu=float(mu), stable=bool(np.all(lam < 0)), modes=tuple(modes)
    )
