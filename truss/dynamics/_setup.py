"""The start of an unloading experiment: equilibrium, slow-manifold direction, initial states.

The definitions (protocols, precursor offsets) are those of :mod:`truss.dynamics._protocols`.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .. import codegen, statics
from ..validation import ParameterError
from ._adiabatic import adiabatic_start

__all__ = ["start_state", "initial_state"]


def start_state(exp):
    """Equilibrium at μ0, its slow-manifold direction dq/dμ and ω_A (per natural time).

    Depends only on the model and the static parameters, so it is computed once per set of them
    (a sweep over rates and phases reuses it); the arrays are returned read-only.
    """
    return _start_cached(exp.model, exp.mu0, exp.dalpha, exp.beta, exp.l0c, exp.alpha)


@lru_cache(maxsize=1024)
def _start_cached(model, mu0, dalpha, beta, l0c, alpha):
    eq = statics.equilibrium(
        mu0, state="inverted", dalpha=dalpha, model=model, beta=beta, l0c=l0c, alpha=alpha
    )
    if not eq.stable:
        raise ParameterError(
            f"mu0={mu0} is at or below the loss of stability of the inverted state for "
            f"dalpha={dalpha} (model {model}); choose a larger mu0"
        )

    def params(mu):
        return codegen.param_vector(model, mu=mu, dalpha=dalpha, beta=beta, l0c=l0c, alpha=alpha)

    mod = codegen.load_model(model)
    h = 1e-6 * max(1.0, abs(mu0))
    Fmu = statics.accel(mod, eq.q, params(mu0 + h)) - statics.accel(mod, eq.q, params(mu0 - h))
    Fmu /= 2 * h
    dq_dmu = np.linalg.solve(statics.accel_jacobian(mod, eq.q, params(mu0)), -Fmu)
    omega_a = eq.mode("antisymmetric").omega
    q = np.array(eq.q, dtype=float)
    for a in (q, dq_dmu):
        a.setflags(write=False)
    return q, dq_dmu, float(omega_a)


def _adiabatic_states(exp, r: np.ndarray) -> np.ndarray:
    """Adiabatic states (positions, velocities) for every rate of ``r`` (per natural time)."""
    out = np.empty(r.shape + (2 * len(exp.start[0]),))
    for rate in np.unique(r):
        s = adiabatic_start(exp, float(rate))
        out[r == rate] = np.concatenate([s.q, s.qdot])
    return out


def initial_state(exp, rate_natural=None, phase=None) -> np.ndarray:
    """State at ``t̂ = 0`` in the model's coordinates (velocities per natural time).

    Vectorised: ``rate_natural`` (per natural time) and ``phase`` (radians) broadcast against
    each other (defaults: the experiment's); the result has shape ``broadcast + (NSTATE,)``.
    """
    q, dq_dmu, omega_a = start_state(exp)
    r = np.asarray(exp.rate_natural if rate_natural is None else rate_natural, dtype=float)
    ph = np.asarray(exp.phase if phase is None else phase, dtype=float)
    r, ph = np.broadcast_arrays(r, ph)
    n = len(q)
    if exp.protocol == "adiabatic":
        y = _adiabatic_states(exp, r)
    else:
        qdot = np.zeros(r.shape + (n,))
        if exp.protocol == "slow-manifold":
            qdot = -r[..., None] * dq_dmu  # dq/dt̂ = (dq/dμ)(dμ/dt̂), dμ/dt̂ = -r
        y = np.concatenate([np.broadcast_to(q, r.shape + (n,)), qdot], axis=-1)
    if exp.psi_a0 == 0.0:
        return y
    dpsi = exp.psi_a0 * np.cos(ph)
    dvel = -exp.psi_a0 * omega_a * np.sin(ph)
    if codegen.is_reduced(exp.model):
        y = y.copy()
        y[..., 1] += dpsi
        y[..., 3] += dvel
        return y
    out = np.empty_like(y)
    for idx in np.ndindex(r.shape):
        # shift ψ_A, dψ_A/dt̂ of the exact state by the precursor (the mapping is applied to the
        # whole state, so the stretching coordinates follow at their slaved values)
        z = np.array(exp.to_reduced(y[idx], exp.mu0), dtype=float)
        z0 = z.copy()
        z[1] += dpsi[idx]
        z[3] += dvel[idx]
        out[idx] = y[idx] + exp.from_reduced(z, exp.mu0) - exp.from_reduced(z0, exp.mu0)
    return out
