"""Rod points of a sweep: one block of the grid with :func:`truss.rod.run`.

The grid is that of the truss sweeps, in the rod's own terms (as in
:func:`truss.rod.compare_with_truss`):

* rate ``|μ̇|`` per t*;
* ``δα̂``: the clamps at ``α(1 ± δα̂/2)`` (the template arch's ``dalpha`` is replaced);
* precursor amplitude: the horizontal body force ``F`` (B/L³) of a pulse lasting half a period
  ``T_A`` of the lowest antisymmetric mode of the perfect arch at μ0, at fixed μ0 (ends held);
  either given (axis ``force``) or set from a target ``γ`` (axis ``gamma``): the pulse leaves
  a free oscillation of the perfect arch at μ0 of amplitude ``θ_pulse(F)``, linear for small
  F (``θ_pulse = k F``, :func:`pulse_response`) and faster than linear beyond (1 % above it at
  ``θ = 0.025 α`` on 21 nodes); the force of a target is found by the secant method from the
  linear estimate (:func:`force_for_amplitude`), so that ``θ_pulse = γ δα``, the analogue of
  the truss's ``ψ_A⁰ = γ |δα̂|`` (an oscillation added to the equilibrium). The rod's own
  θ_osc (half the peak-to-peak of θ in the first ``T_A`` after the pulse, during the
  unloading, which the imperfection also excites) is reported as ``gamma_measured = θ_osc/δα``;
* precursor phase ``φ`` (rad): the ends are held at μ0 for ``φ/(2π) T_A`` after the pulse
  before the unloading starts, so the oscillation's phase at the start runs over one period
  while μ0 stays fixed.

Times (``t_snap``, ``t_theta_max``) are counted from the start of the unloading (the end of the
hold), in t*. With the template's ``error_estimate`` every point is run a second time with half
the time step and ``<name>_error = 2 |v(dt) - v(dt/2)|`` (Newmark-β is second order, so the
difference is about 3/4 of the error of ``v(dt)``; the factor 2 makes it a bound). With the
template's ``accuracy`` or ``mesh_error`` the estimate is the rod's own
(:func:`truss.rod.run`: step doubling to the requested accuracy, Richardson in the nodes;
``t_snap_error`` is then NaN, the rod not estimating it).
"""

from __future__ import annotations

import dataclasses
import math
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache

import numpy as np

from .. import rod
from ._definition import SweepDefinition

__all__ = ["variables", "coords", "dataset_attrs", "compute_block", "locate"]

_VALUES = {
    "theta_max": ("rad", "max |theta| of the midpoint tangent angle over the window"),
    "theta_osc": ("rad", "precursor amplitude: half the peak-to-peak of theta before the snap"),
    "amplification": ("1", "amplification A = theta_max/theta_osc (NaN without a precursor)"),
    "growth": ("1", "growth G = theta_max/(alpha dalpha) (NaN for dalpha = 0)"),
    "gamma_measured": ("1", "rod's precursor ratio theta_osc/(alpha dalpha) (NaN for dalpha = 0)"),
    "mu_snap": ("1", "mu at the snap (first upward zero crossing of the midpoint height)"),
    "t_snap": ("t*", "snap instant, from the start of the unloading"),
    "t_theta_max": ("t*", "instant of max |theta|, from the start of the unloading"),
}
_ERRORS = ("theta_max", "theta_osc", "amplification", "growth", "mu_snap", "t_snap")
_COUNTS = {
    "steps": "accepted time steps",
    "rejected_steps": "rejected time steps",
    "newton_iterations": "Newton iterations",
}


def variables(d: SweepDefinition) -> dict:
    """``{name: (dtype, attrs)}`` of the grid variables of a rod sweep, in storage order."""
    out = {k: (np.dtype(float), {"units": u, "long_name": n}) for k, (u, n) in _VALUES.items()}
    if d.template.estimates:
        for k in _ERRORS:
            out[f"{k}_error"] = (
                np.dtype(float),
                {
                    "units": _VALUES[k][0],
                    "long_name": f"estimated error of {k} ({_method(d)})",
                },
            )
    if d.template.accuracy is not None:
        out["dt_used"] = (np.dtype(float), {"units": "t*", "long_name": "time step of the values"})
    if d.amp_name == "gamma":
        out["force"] = (
            np.dtype(float),
            {
                "units": "B/L^3",
                "long_name": "body force of the precursor pulse for the target gamma",
            },
        )
    for k, n in _COUNTS.items():
        out[k] = (np.dtype(np.int64), {"units": "1", "long_name": n})
    return out


def _method(d: SweepDefinition) -> str:
    t = d.template
    if not t.rod_control:
        return "time step: 2 |v(dt) - v(dt/2)|"
    parts = []
    if t.accuracy is not None:
        parts.append(f"time: step doubling to a relative {t.accuracy:g} on theta_max")
    if t.mesh_error:
        parts.append("mesh: Richardson on half as many edges")
    return "truss.rod.run " + " + ".join(parts)


def coords(d: SweepDefinition) -> dict:
    rates, dalphas, amps, phases = d.axes
    if d.amp_name == "force":
        amp = {"units": "B/L^3", "long_name": "body force of the precursor pulse"}
    else:
        amp = {
            "units": "1",
            "long_name": "target precursor ratio: free oscillation left by the pulse / delta alpha",
        }
    return {
        "rate": ("rate", rates, {"units": "1/(t*)", "long_name": "unloading rate |dmu/dt|"}),
        "dalpha": (
            "dalpha",
            dalphas,
            {"units": "1", "long_name": "imperfection delta alpha/alpha"},
        ),
        d.amp_name: (d.amp_name, amps, amp),
        "phase": (
            "phase",
            phases,
            {"units": "rad", "long_name": "precursor phase (hold of phase/(2 pi) T_A)"},
        ),
    }


def dataset_attrs(d: SweepDefinition) -> dict:
    t = d.template
    a, p = t.arch, t.protocol
    return {
        "title": "vmtruss rod unloading sweep",
        "sweep_model": "rod",
        "model": "rod",
        "alpha": float(a.alpha),
        "n_nodes": int(a.n_nodes),
        "extensibility": float(a.extensibility),
        "mu0": float(p.mu0),
        "loading": p.loading,
        "scheme": p.scheme,
        "dt": float(p.dt),
        "dt_units": "t*",
        "window": p.window,
        "t_star": float(p.t_star),
        "time_unit": "t*",
        "t_antisymmetric": period(a, p.mu0, p.t_star),
        "t_antisymmetric_units": "t*",
        **(
            {"pulse_response": pulse_response(a, p), "pulse_response_units": "rad per B/L^3"}
            if d.amp_name == "gamma"
            else {}
        ),
        "error_estimate": int(t.error_estimate),
        "error_method": _method(d) if t.estimates else "none",
        "n_cases": d.n_points,
        "conventions": "truss.rod._model (L = B = rho A = 1; times in t* = t_star L^2 "
        "sqrt(rho A/B); angles in rad)",
    }


@lru_cache(maxsize=64)
def period(arch, mu0: float, t_star: float) -> float:
    """``T_A``: period (t*) of the lowest antisymmetric mode of the perfect arch at ``mu0``."""
    # the lowest-frequency antisymmetric mode (an argmin over the mirror scores picks any of
    # the antisymmetric modes: their scores all tie at -1 to round-off)
    return rod.antisymmetric_period(dataclasses.replace(arch, dalpha=0.0), mu0, t_star)


#: Body force (B/L³) of the calibration pulse of :func:`pulse_response`.
F_REF: float = 1.0


@lru_cache(maxsize=64)
def pulse_response(arch, protocol) -> float:
    """``k``: amplitude (rad) of the free oscillation of θ that a pulse of unit force leaves in
    the perfect arch at μ0 (ends held for one period ``T_A`` after the pulse, θ_osc measured
    over that period, force :data:`F_REF`), per unit force (rad per B/L³)."""
    return pulse_amplitude(arch, protocol, F_REF) / F_REF


@lru_cache(maxsize=256)
def pulse_amplitude(arch, protocol, force: float) -> float:
    """θ_pulse (rad): the amplitude of the free oscillation of θ that a pulse of ``force``
    (B/L³) leaves in the perfect arch at μ0 (see :func:`pulse_response`)."""
    t_a = period(arch, protocol.mu0, protocol.t_star)
    proto = dataclasses.replace(
        protocol,
        rate=1.0,
        force=float(force),
        force_start=0.0,
        force_duration=0.5 * t_a,
        t_hold=1.5 * t_a,
        theta_osc_window=t_a,
        window="to-snap",
    )
    return float(rod.run(dataclasses.replace(arch, dalpha=0.0), proto).theta_osc)


#: Relative accuracy of the force that gives a target θ_pulse (secant on the pulse's response).
PULSE_RTOL = 1e-6


@lru_cache(maxsize=1024)
def force_for_amplitude(arch, protocol, theta: float) -> float:
    """The force F (B/L³) whose pulse leaves θ_pulse = ``theta`` (rad): the linear estimate
    ``theta / k`` refined by the secant method on :func:`pulse_amplitude` (the response grows
    faster than linearly: measured 1 % above it at θ = 0.025 α on 21 nodes), to
    :data:`PULSE_RTOL`."""
    if theta == 0.0:
        return 0.0
    f0 = theta / pulse_response(arch, protocol)
    g0 = pulse_amplitude(arch, protocol, f0) - theta
    f1 = f0 * theta / (theta + g0)
    for _ in range(8):
        g1 = pulse_amplitude(arch, protocol, f1) - theta
        if abs(g1) <= PULSE_RTOL * theta or g1 == g0:
            return f1
        f0, f1, g0 = f1, f1 - g1 * (f1 - f0) / (g1 - g0), g1
    raise ArithmeticError(f"no pulse force gives theta_pulse = {theta:g} rad")


def _force(d: SweepDefinition, dalpha: float, amp: float) -> float:
    if d.amp_name == "force":
        return amp
    t = d.template
    return force_for_amplitude(t.arch, t.protocol, amp * t.arch.alpha * abs(dalpha))


def _protocol(d: SweepDefinition, rate: float, force: float, phase: float, t_a: float):
    pulse = 0.5 * t_a
    hold = (pulse if force != 0.0 else 0.0) + (phase / (2 * math.pi)) * t_a
    return dataclasses.replace(
        d.template.protocol, rate=rate, force=force, force_duration=pulse, t_hold=hold
    )


def _values(r, hold: float) -> dict:
    def num(x):
        return math.nan if x is None else float(x)

    da = r.arch.delta_alpha
    return {
        "theta_max": float(r.theta_max),
        "theta_osc": float(r.theta_osc),
        "amplification": num(r.amplification),
        "growth": num(r.growth),
        "gamma_measured": r.theta_osc / da if da != 0.0 else math.nan,
        "mu_snap": num(r.mu_snap),
        "t_snap": num(r.t_snap) - hold,
        "t_theta_max": float(r.t_theta_max) - hold,
        "steps": int(r.stats["steps"]),
        "rejected_steps": int(r.stats["rejected_steps"]),
        "newton_iterations": int(r.stats["newton_iterations"]),
    }


def _point(d: SweepDefinition, rate, dalpha, amp, phase) -> dict:
    t = d.template
    arch = dataclasses.replace(t.arch, dalpha=dalpha)
    t_a = period(t.arch, t.protocol.mu0, t.protocol.t_star)
    force = _force(d, dalpha, amp)
    proto = _protocol(d, rate, force, phase, t_a)
    if t.rod_control:
        r = rod.run(arch, proto, accuracy=t.accuracy, mesh_error=t.mesh_error)
        out = _values(r, proto.t_hold)
        total = r.errors["total"]
        for k in _ERRORS:
            v = total.get(k)
            out[f"{k}_error"] = math.nan if v is None else float(v)
        if t.accuracy is not None:
            out["dt_used"] = float(r.errors["dt"])
    else:
        out = _values(rod.run(arch, proto), proto.t_hold)
    if d.amp_name == "gamma":
        out["force"] = force
    if t.error_estimate and not t.rod_control:
        fine = _values(rod.run(arch, dataclasses.replace(proto, dt=proto.dt / 2)), proto.t_hold)
        for k in _ERRORS:
            out[f"{k}_error"] = 2.0 * abs(out[k] - fine[k])
    return out


def compute_block(d: SweepDefinition, sl: tuple[slice, ...], n_threads: int = 1) -> dict:
    """The variables of the points ``sl`` of the grid (see :func:`truss.sweeps._truss.
    compute_block` for the layout); ``n_threads`` rod runs at a time (threads: the rod's time
    loop releases the GIL)."""
    rates, dalphas, forces, phases = d.axes
    idx = [np.arange(s.start, s.stop) for s in sl]
    shape = tuple(i.size for i in idx)
    points = [
        (float(rates[a]), float(dalphas[b]), float(forces[c]), float(phases[e]))
        for a in idx[0]
        for b in idx[1]
        for c in idx[2]
        for e in idx[3]
    ]

    def one(p):
        try:
            return _point(d, *p), None
        except (RuntimeError, ValueError, ArithmeticError) as exc:
            return None, f"{type(exc).__name__}: {exc}"

    if n_threads > 1 and len(points) > 1:
        with ThreadPoolExecutor(max_workers=min(n_threads, len(points))) as pool:
            results = list(pool.map(one, points))
    else:
        results = [one(p) for p in points]
    specs = variables(d)
    values = {
        k: np.full(shape, 0 if dt.kind == "i" else np.nan, dtype=dt) for k, (dt, _) in specs.items()
    }
    status = np.ones(shape, dtype=np.int8)
    messages = {}
    for i, (res, msg) in enumerate(results):
        at = np.unravel_index(i, shape)
        if res is None:
            status[at] = 2
            messages[i] = msg
            continue
        for k in specs:
            values[k][at] = res[k]
    return {"values": values, "status": status, "messages": messages}


def locate(d: SweepDefinition, index: tuple[int, ...]) -> str:
    rates, dalphas, amps, phases = d.axes
    ir, j, k, ip = index
    amp = f"force={amps[k]:.6g} B/L^3" if d.amp_name == "force" else f"gamma={amps[k]:.6g}"
    return (
        f"rate={rates[ir]:.6g} per t*, dalpha={dalphas[j]:.6g}, {amp}, phase={phases[ip]:.6g} rad"
    )
