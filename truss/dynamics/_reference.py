"""Reference integration of an unloading experiment with SciPy ``solve_ivp``.

The right-hand side is the generated model's ``rhs`` with ``μ = μ(t̂)`` of the protocol; the
Jacobian ``jac`` is passed to the implicit integrators (``Radau``, ``BDF``, ``LSODA``), useful for
the stiff exact truss at small α. The snap is a terminal event (first upward zero of ψ_S), after
which a second segment integrates to the window's end; ``max|ψ_A|`` is located on the dense output
(roots of dψ_A/dt̂ by Brent's method), never taken from the step values.

The ends of the windows defined by the trajectory (:mod:`truss.dynamics._protocols`) are SciPy
events too: ``μ(t̂) = μ_end`` (``"unstable-region"``, ``"to-zero"``; non-terminal before the snap,
terminal in the second segment) and the first ``dψ_S/dt̂ = 0`` after the snap
(``"first-stroke"``, terminal in the second segment).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp as _solve_ivp
from scipy.optimize import brentq

from .. import codegen
from ._experiment import INTEGRATORS, Experiment
from ._protocols import T_STOP_EXTRA, mu_of_t, t_stop, window_end, window_mu_level

__all__ = [
    "INTEGRATORS",
    "IntegrationBudgetExceeded",
    "Trajectory",
    "integrate",
    "max_abs_on",
]


class Trajectory:
    """A piecewise dense trajectory in natural time.

    ``__call__(t)`` returns the model state(s) at natural time(s) ``t`` (shape ``(NSTATE,)`` or
    ``(NSTATE, len(t))``); ``reduced(t)`` returns ``(ψ_S, ψ_A, dψ_S/dt̂, dψ_A/dt̂)``.
    ``t_snap`` is the snap instant and ``t_window`` the end of the experiment's named window
    (None for a window pair, or when the integration stopped at the snap), both natural time.
    """

    def __init__(
        self, exp: Experiment, segments: list, t_snap: float | None, t_window: float | None = None
    ):
        self.exp = exp
        self.segments = segments  # list of (t0, t1, OdeSolution)
        self.t_snap = t_snap
        self.t_window = t_window
        self.ts = np.concatenate(
            [s[2].ts if i == 0 else s[2].ts[1:] for i, s in enumerate(segments)]
        )

    @property
    def t_end(self) -> float:
        """Last integrated natural time."""
        return self.segments[-1][1]

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        scalar = t.ndim == 0
        t = np.atleast_1d(t)
        t_end = self.t_end * (1 + 1e-14)
        if t.size and not (np.all(t >= 0.0) and np.all(t <= t_end)):
            raise ValueError(
                f"times must lie in the integrated interval [0, {self.t_end:.10g}] (natural "
                f"time); got [{t.min():.10g}, {t.max():.10g}]"
            )
        out = np.empty((self.segments[0][2](0.0).size, t.size))
        for k, (t0, t1, sol) in enumerate(self.segments):
            last = k == len(self.segments) - 1
            m = (t >= t0) & ((t < t1) | (last & (t <= t_end)))
            if np.any(m):
                out[:, m] = sol(t[m])
        return out[:, 0] if scalar else out

    def reduced(self, t):
        y = self(t)
        if codegen.is_reduced(self.exp.model):
            return y
        # the ψ components of the exact conversion do not depend on μ (only the widths do)
        return self.exp.to_reduced(y, self.exp.mu0)

    def mu(self, t):
        """μ(t̂) of the protocol."""
        e = self.exp
        return mu_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural)


#: Budget of one ``solve_ivp`` call in right-hand-side evaluations:
#: ``RHS_BUDGET_BASE + RHS_BUDGET_PER_TIME × (length of the interval, natural time)``. Measured
#: work: 1-3 evaluations per natural time unit for the reduced models at the default
#: tolerances, about 160 for β = 1, L0C = 4 and about 210 for the exact truss at α = 0.05 with
#: Radau; the budget is reached only when the step size collapses.
RHS_BUDGET_BASE: int = 200_000
RHS_BUDGET_PER_TIME: float = 5_000.0


class IntegrationBudgetExceeded(RuntimeError):
    """The reference integration used more right-hand-side evaluations than its budget."""


def _rhs_factory(exp: Experiment):
    mod = exp.module
    p = list(exp.params(exp.mu0))
    i_mu = mod.PARAMS.index("mu")
    e = exp
    calls = [0, 0]  # evaluations so far, budget

    def rhs(t, y):
        calls[0] += 1
        if calls[0] > calls[1]:
            raise IntegrationBudgetExceeded(
                f"reference integration stopped at t = {t:.6g} (natural time) after {calls[1]} "
                "right-hand-side evaluations, its budget for this interval: the step size "
                "collapsed (a stiff or diverging trajectory); loosen rtol/atol, try an implicit "
                "integrator, or shorten the window"
            )
        p[i_mu] = mu_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural)
        return mod.rhs(t, y, *p)

    rhs.calls = calls

    def jac(t, y):
        p[i_mu] = mu_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural)
        return mod.jac(t, y, *p)

    return rhs, jac


def _psi_s_event(exp: Experiment):
    if codegen.is_reduced(exp.model):

        def ev(t, y):
            return y[0]

    else:

        def ev(t, y):
            return exp.to_reduced(y, exp.mu0)[0]

    ev.terminal = True
    ev.direction = 1.0
    return ev


def _stroke_event(exp: Experiment):
    """``dψ_S/dt̂`` going from + to -: the end of the snap stroke (terminal)."""
    if codegen.is_reduced(exp.model):

        def ev(t, y):
            return y[2]

    else:

        def ev(t, y):
            return exp.to_reduced(y, exp.mu0)[2]

    ev.terminal = True
    ev.direction = -1.0
    return ev


def _mu_event(exp: Experiment, level: float, terminal: bool):
    """``μ(t̂) - level`` going from + to - (unloading)."""
    e = exp

    def ev(t, y):
        return mu_of_t(t, e.mu0, e.rate_natural, e.protocol, e.t_ramp_natural) - level

    ev.terminal = terminal
    ev.direction = -1.0
    return ev


def _t_stop(exp: Experiment) -> float:
    return t_stop(exp.mu0, exp.rate_natural, exp.protocol, exp.t_ramp_natural)


def integrate(exp: Experiment, y0=None, *, stop_at_snap=False) -> Trajectory:
    """Integrate from ``y0`` (default: the experiment's start) through the snap and to the end
    of the experiment's window, with the experiment's integrator and tolerances.

    Raises
    ------
    RuntimeError
        If the integrator fails or no snap occurs before μ reaches ``MU_STOP``.
    """
    rhs, jac = _rhs_factory(exp)
    integrator = exp.integrator
    kw = dict(method=integrator, rtol=exp.rtol, atol=exp.atol, dense_output=True)
    if integrator in ("Radau", "BDF", "LSODA"):
        kw["jac"] = jac
    t_stop = _t_stop(exp)
    ev = _psi_s_event(exp)
    y0 = np.asarray(exp.y0 if y0 is None else y0, dtype=float)
    window = exp.window_natural
    if isinstance(window, tuple):
        # explicit window: integrate to its end, recording the snap if it happens
        ev.terminal = False
        t_end = window[1]
        sol = solve_ivp(rhs, (0.0, t_end), y0, events=ev, **kw)
        _check(sol)
        t_snap = float(sol.t_events[0][0]) if len(sol.t_events[0]) else None
        return Trajectory(exp, [(0.0, float(sol.t[-1]), sol.sol)], t_snap)
    c = exp.coefficients
    level = window_mu_level(window, c["b1"], c["b2"])
    events = ev if level is None else [ev, _mu_event(exp, level, terminal=False)]
    sol = solve_ivp(rhs, (0.0, t_stop), y0, events=events, **kw)
    _check(sol)
    if sol.status != 1 or not len(sol.t_events[0]):
        raise RuntimeError(
            f"no snap-through by t = {t_stop:.6g} natural time (rate {exp.rate_natural:g} per "
            "natural time); the trajectory did not cross psi_s = 0 upwards"
        )
    t_snap = float(sol.t_events[0][0])
    y_snap = sol.y_events[0][0]
    segments = [(0.0, t_snap, sol.sol)]
    if stop_at_snap:
        return Trajectory(exp, segments, t_snap)
    if window in ("to-snap", "through-snap"):
        t_end = window_end(window, t_snap, exp.t_osc)
        if t_end > t_snap:
            sol2 = solve_ivp(rhs, (t_snap, t_end), y_snap, **kw)
            _check(sol2)
            segments.append((t_snap, t_end, sol2.sol))
        return Trajectory(exp, segments, t_snap, t_end)
    if level is not None and len(sol.t_events[1]):
        # μ reached μ_end before the snap: the window ends there (see _protocols)
        return Trajectory(exp, segments, t_snap, float(sol.t_events[1][0]))
    if level is not None:
        t_bound, end_ev = t_stop, _mu_event(exp, level, terminal=True)
        what = f"mu = {level:.6g}"
    else:
        t_bound, end_ev = t_snap + T_STOP_EXTRA, _stroke_event(exp)
        what = "the end of the first stroke (dpsi_s/dt = 0)"
    sol2 = solve_ivp(rhs, (t_snap, t_bound), y_snap, events=end_ev, **kw)
    _check(sol2)
    if sol2.status != 1 or not len(sol2.t_events[0]):
        raise RuntimeError(
            f"the {window!r} window did not end: no {what} between the snap at "
            f"t = {t_snap:.10g} and t = {t_bound:.6g} (natural time)"
        )
    t_end = float(sol2.t_events[0][0])
    segments.append((t_snap, t_end, sol2.sol))
    return Trajectory(exp, segments, t_snap, t_end)


def solve_ivp(rhs, span, y0, **kw):
    """``scipy.integrate.solve_ivp`` with the evaluation budget of ``rhs`` (from
    :func:`_rhs_factory`) reset for the interval ``span``."""
    budget = getattr(rhs, "calls", None)
    if budget is not None:
        budget[0] = 0
        budget[1] = int(RHS_BUDGET_BASE + RHS_BUDGET_PER_TIME * abs(span[1] - span[0]))
    return _solve_ivp(rhs, span, y0, **kw)


def _check(sol):
    if sol.status == -1:
        raise RuntimeError(f"integration failed: {sol.message}")


def max_abs_on(traj: Trajectory, index: int, t0: float, t1: float, *, subdivide: int = 4):
    """``(max |x_index|, t_at_max)`` over ``[t0, t1]`` (natural time), ``x`` the reduced state.

    Candidates are the end points and the roots of the derivative component
    (``index + 2``) on the dense output, bracketed on every step (each step subdivided
    ``subdivide`` times) and located by Brent's method.
    """
    ts = traj.ts
    grid = [t0]
    for a, b in zip(ts[:-1], ts[1:], strict=True):
        lo, hi = max(a, t0), min(b, t1)
        if hi > lo:
            grid.extend(np.linspace(lo, hi, subdivide + 1)[1:])
    grid = np.unique(np.clip(np.asarray(grid), t0, t1))
    z = traj.reduced(grid)
    x, dx = z[index], z[index + 2]
    best_v, best_t = abs(x[0]), grid[0]
    if abs(x[-1]) > best_v:
        best_v, best_t = abs(x[-1]), grid[-1]

    def d(t):
        return float(traj.reduced(t)[index + 2])

    for i in np.nonzero(np.sign(dx[:-1]) * np.sign(dx[1:]) < 0)[0]:
        tr = brentq(
            d,
            grid[i],
            grid[i + 1],
            xtol=1e-15 * max(1.0, grid[i + 1]),
            rtol=4 * np.finfo(float).eps,
            maxiter=200,
        )
        v = abs(float(traj.reduced(tr)[index]))
        if v > best_v:
            best_v, best_t = v, tr
    for i in np.nonzero(dx == 0)[0]:
        if abs(x[i]) > best_v:
            best_v, best_t = abs(x[i]), grid[i]
    return float(best_v), float(best_t)
