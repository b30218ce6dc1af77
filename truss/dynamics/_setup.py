"""Validated set-up of an unloading experiment and its initial state (see ``_protocols``)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..validation import ParameterError, as_choice, as_finite, as_nonnegative, as_positive
from ..statics import _closed_form as cf
from ..statics._api import equilibrium, from_reduced, to_reduced
from ..statics._equilibrium import accel, accel_jacobian
from ..statics._models import MODELS, coefficients, is_reduced, load, param_vector
from ._protocols import PROTOCOLS, WINDOWS

__all__ = ["TIME_UNITS", "Experiment", "make_experiment", "initial_state"]

#: Time units of rates and times in the API: the paper's ``t̃ = t̂/t_osc`` or natural time ``t̂``.
TIME_UNITS: tuple[str, ...] = ("t_osc", "natural")


@dataclass(frozen=True)
class Experiment:
    """A validated unloading experiment (all times in natural time units internally).

    Attributes
    ----------
    model : str
    rate_natural : float
        ``r = |dμ/dt̂|`` per natural time.
    mu0, dalpha, psi_a0, phase : float
        Initial end-shortening, imperfection δα̂, precursor amplitude ψ_A⁰, phase (radians).
    protocol : str
    t_ramp_natural : float
        Ramp duration (natural time; used by ``"ramp"`` only).
    beta, l0c : float
    alpha : float or None
        Clamp angle (radians), exact model only.
    t_osc : float
        The time unit ``t_osc`` in natural time units (default 9.477).
    time_unit : str
        Unit of the user-facing rates and times (``"t_osc"`` or ``"natural"``).
    window : str or tuple
        A named window or ``(start, end)`` in natural time.
    """

    model: str
    rate_natural: float
    mu0: float
    dalpha: float
    psi_a0: float
    phase: float
    protocol: str
    t_ramp_natural: float
    beta: float
    l0c: float
    alpha: float | None
    t_osc: float
    time_unit: str
    window: object

    @property
    def unit_scale(self) -> float:
        """Natural time per user time unit (``t_osc`` or 1)."""
        return self.t_osc if self.time_unit == "t_osc" else 1.0

    def to_reduced(self, y, mu: float):
        """Reduced variables (ψ_S, ψ_A, dψ_S/dt̂, dψ_A/dt̂) of a model state at ``mu``."""
        return to_reduced(
            self.model, y, mu=mu, dalpha=self.dalpha, alpha=self.alpha, beta=self.beta, l0c=self.l0c
        )

    def from_reduced(self, z, mu: float, dmu: float = 0.0):
        """Model state of reduced variables ``z`` at ``mu`` (``dmu`` = dμ/dt̂)."""
        return from_reduced(
            self.model,
            z,
            mu=mu,
            dalpha=self.dalpha,
            alpha=self.alpha,
            beta=self.beta,
            l0c=self.l0c,
            dmu=dmu,
        )

    def params(self, mu: float) -> tuple:
        """The generated model's parameter tuple at end-shortening ``mu``."""
        return param_vector(
            self.model, mu=mu, dalpha=self.dalpha, beta=self.beta, l0c=self.l0c, alpha=self.alpha
        )


def make_experiment(
    rate,
    *,
    mu0=0.35,
    dalpha=0.0,
    psi_a0=0.0,
    phase=0.0,
    protocol="rest",
    model="linear",
    beta=0.110,
    l0c=0.655,
    alpha=None,
    t_osc=9.477,
    time_unit="t_osc",
    window="through-snap",
    t_ramp=1.0,
) -> Experiment:
    """Validate the inputs of :func:`truss.dynamics.simulate` (see there for their meaning)."""
    time_unit = as_choice("time_unit", time_unit, TIME_UNITS)
    t_osc = as_positive("t_osc", t_osc)
    scale = t_osc if time_unit == "t_osc" else 1.0
    rate = as_positive(f"rate (per {'t_osc' if time_unit == 't_osc' else 'natural time'})", rate)
    model = as_choice("model", model, MODELS)
    protocol = as_choice("protocol", protocol, PROTOCOLS)
    mu0 = as_finite("mu0", mu0)
    dalpha = as_finite("dalpha", dalpha)
    psi_a0 = as_nonnegative("psi_a0", psi_a0)
    phase = as_finite("phase (radians)", phase)
    beta = as_positive("beta", beta)
    l0c = as_positive("l0c", l0c)
    t_ramp = as_positive(f"t_ramp (in {time_unit} units)", t_ramp)
    if model == "exact":
        if alpha is None:
            raise ParameterError("alpha (clamp angle, radians) is required by the exact model")
        alpha = as_positive("alpha (radians)", alpha)
        if alpha >= 1.0:
            raise ParameterError(f"alpha must be a finite number in (0, 1) radians (got {alpha})")
    elif alpha is not None:
        raise ParameterError(
            "alpha is only used by model='exact' (got a value for a reduced model)"
        )
    if isinstance(window, str):
        window = as_choice("window", window, WINDOWS)
    else:
        try:
            w0, w1 = window
        except (TypeError, ValueError):
            raise ParameterError(
                f"window must be one of {WINDOWS} or a pair (start, end) (got {window!r})"
            ) from None
        w0 = as_nonnegative(f"window start (in {time_unit} units)", w0)
        w1 = as_finite(f"window end (in {time_unit} units)", w1)
        if not w1 > w0:
            raise ParameterError(f"window must end after it begins (got start={w0}, end={w1})")
        window = (w0 * scale, w1 * scale)
    coef = coefficients(beta, l0c)
    mu_loss, loss = cf.loss_of_inverted_state(coef)
    mu_star, _ = cf.fold_closed_form(coef)
    if not mu0 > mu_loss:
        what = "mu_c" if loss == "pitchfork" else "mu*"
        raise ParameterError(
            f"mu0 must be > {what} = {mu_loss:.6g} (the inverted state loses stability there; the "
            f"symmetric fold is at mu* = {mu_star:.6g}) (got {mu0})"
        )
    return Experiment(
        model=model,
        rate_natural=rate / scale,
        mu0=mu0,
        dalpha=dalpha,
        psi_a0=psi_a0,
        phase=phase,
        protocol=protocol,
        t_ramp_natural=t_ramp * scale,
        beta=beta,
        l0c=l0c,
        alpha=alpha,
        t_osc=t_osc,
        time_unit=time_unit,
        window=window,
    )


def _start(exp: Experiment):
    """Equilibrium at μ0, its slow-manifold direction dq/dμ and ω_A (per natural time).

    Depends only on the model and the static parameters, so it is computed once per set of them
    (a sweep over rates and phases reuses it); the arrays are returned read-only.
    """
    return _start_cached(exp.model, exp.mu0, exp.dalpha, exp.beta, exp.l0c, exp.alpha)


@lru_cache(maxsize=1024)
def _start_cached(model, mu0, dalpha, beta, l0c, alpha):
    eq = equilibrium(
        mu0, state="inverted", dalpha=dalpha, model=model, beta=beta, l0c=l0c, alpha=alpha
    )
    if not eq.stable:
        raise ParameterError(
            f"mu0={mu0} is at or below the loss of stability of the inverted state for "
            f"dalpha={dalpha} (model {model}); choose a larger mu0"
        )

    def params(mu):
        return param_vector(model, mu=mu, dalpha=dalpha, beta=beta, l0c=l0c, alpha=alpha)

    mod = load(model)
    h = 1e-6 * max(1.0, abs(mu0))
    Fmu = accel(mod, eq.q, params(mu0 + h)) - accel(mod, eq.q, params(mu0 - h))
    Fmu /= 2 * h
    dq_dmu = np.linalg.solve(accel_jacobian(mod, eq.q, params(mu0)), -Fmu)
    omega_a = eq.mode("antisymmetric").omega
    q = np.array(eq.q, dtype=float)
    for a in (q, dq_dmu):
        a.setflags(write=False)
    return q, dq_dmu, float(omega_a)


def initial_state(exp: Experiment, rate_natural=None, phase=None) -> np.ndarray:
    """State at ``t̂ = 0`` in the model's coordinates (velocities per natural time).

    Vectorised: ``rate_natural`` (per natural time) and ``phase`` (radians) broadcast against
    each other (defaults: the experiment's); the result has shape ``broadcast + (NSTATE,)``.
    """
    q, dq_dmu, omega_a = _start(exp)
    r = np.asarray(exp.rate_natural if rate_natural is None else rate_natural, dtype=float)
    ph = np.asarray(exp.phase if phase is None else phase, dtype=float)
    r, ph = np.broadcast_arrays(r, ph)
    n = len(q)
    qdot = np.zeros(r.shape + (n,))
    if exp.protocol == "slow-manifold":
        qdot = -r[..., None] * dq_dmu  # dq/dt̂ = (dq/dμ)(dμ/dt̂), dμ/dt̂ = -r
    y = np.concatenate([np.broadcast_to(q, r.shape + (n,)), qdot], axis=-1)
    if exp.psi_a0 == 0.0:
        return y
    dpsi = exp.psi_a0 * np.cos(ph)
    dvel = -exp.psi_a0 * omega_a * np.sin(ph)
    if is_reduced(exp.model):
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
